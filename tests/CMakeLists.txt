find_package(GTest REQUIRED)
include(GoogleTest)

# Every tests/unit/<name>_test.cpp is one test executable, discovered by CTest.
file(GLOB unit_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*_test.cpp)
foreach(source ${unit_tests})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE lyapcert::lyapcert GTest::gtest_main nlohmann_json::nlohmann_json)
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    LYAPCERT_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
    LYAPCERT_CLI="$<TARGET_FILE:lyapcert_cli>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()
# The signature test makes its keys with OpenSSL (as openssl genpkey would).
find_package(OpenSSL 3 REQUIRED COMPONENTS Crypto)
target_link_libraries(certificate_test PRIVATE OpenSSL::Crypto)

# CLI-level tests (golden outputs, bad inputs, browser) register themselves here.
file(GLOB cli_cmake CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cmake)
foreach(file ${cli_cmake})
  include(${file})
endforeach()

# Fuzz targets over their seed corpus (libFuzzer with LYAPCERT_FUZZ, `make fuzz`).
add_subdirectory(fuzz)
