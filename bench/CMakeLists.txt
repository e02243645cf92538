find_package(benchmark REQUIRED)
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(source ${bench_sources})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE lyapcert::lyapcert benchmark::benchmark)
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/src)
endforeach()

# Large positions logs for the memory-at-scale figures (docs/performance.md).
add_executable(make_tracking_log ${CMAKE_CURRENT_SOURCE_DIR}/make_tracking_log.cpp)

# The noisy-rate table of docs/verdict.md ("The reported rate").
add_executable(noisy_rate_table ${CMAKE_CURRENT_SOURCE_DIR}/noisy_rate_table.cpp)
target_link_libraries(noisy_rate_table PRIVATE lyapcert::lyapcert)
target_include_directories(noisy_rate_table PRIVATE ${CMAKE_SOURCE_DIR}/tests/unit)
