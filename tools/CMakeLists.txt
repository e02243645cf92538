# Developer tools, not installed. make_fixtures regenerates tests/data/suite/.
add_executable(make_fixtures make_fixtures.cpp)
target_link_libraries(make_fixtures PRIVATE lyapcert::lyapcert)
target_include_directories(make_fixtures PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_compile_definitions(make_fixtures PRIVATE
  LYAPCERT_FIXTURE_DIR="${CMAKE_SOURCE_DIR}/tests/data/suite")
target_compile_options(make_fixtures PRIVATE ${LYAPCERT_WARNINGS})
