cmake_minimum_required(VERSION 3.22)
project(lyapcert VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)  # for clang-tidy (tests/cli/tidy.cmake)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(LYAPCERT_BUILD_TESTS "Build the tests" ON)
option(LYAPCERT_BUILD_BENCHMARKS "Build the benchmarks" ON)
option(LYAPCERT_BUILD_EXAMPLES "Build the examples" ON)
# Skipped, with a warning, when pybind11 or the Python headers are missing (python/CMakeLists.txt).
option(LYAPCERT_BUILD_PYTHON "Build the Python package (pybind11-dev, python3-dev, python3-numpy)" ON)
# Warnings are errors in the project's own targets (the library and the CLI);
# not in tests, benchmarks and examples, whose gtest/benchmark macros and
# third-party headers would make a compiler upgrade break the build for
# nothing. Off for a distribution build with another compiler.
option(LYAPCERT_WERROR "Treat warnings as errors in the library and the CLI" ON)
set(LYAPCERT_WARNINGS -Wall -Wextra -Wpedantic $<$<BOOL:${LYAPCERT_WERROR}>:-Werror>)

include(GNUInstallDirs)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
# Header-only (Boost.Math's exact binomial bounds): no link dependency to export.
find_package(Boost 1.74 REQUIRED)

# One version source: project(VERSION) -> generated header.
configure_file(cmake/version.h.in ${CMAKE_BINARY_DIR}/include/lyapcert/version.h @ONLY)

add_library(lyapcert)
add_library(lyapcert::lyapcert ALIAS lyapcert)
target_include_directories(lyapcert
  PUBLIC
    $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include>
    $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(lyapcert PUBLIC Eigen3::Eigen PRIVATE nlohmann_json::nlohmann_json Threads::Threads)
target_include_directories(lyapcert SYSTEM PRIVATE ${Boost_INCLUDE_DIRS})
target_compile_options(lyapcert PRIVATE ${LYAPCERT_WARNINGS})
# Each component adds its own sources (src/<component>/CMakeLists.txt).
add_subdirectory(src)

add_subdirectory(apps/lyapcert)
add_subdirectory(tools)
if(LYAPCERT_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(LYAPCERT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(LYAPCERT_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(LYAPCERT_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

include(cmake/install.cmake)
