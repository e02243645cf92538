# A tiny outside project built against the installed lyapcert package.
cmake_minimum_required(VERSION 3.22)
project(lyapcert_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(lyapcert REQUIRED)
add_executable(consumer ${CMAKE_CURRENT_SOURCE_DIR}/../../examples/01_certify_simulated_loop.cpp)
target_link_libraries(consumer PRIVATE lyapcert::lyapcert)
