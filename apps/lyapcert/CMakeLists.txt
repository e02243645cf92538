add_executable(lyapcert_cli main.cpp stop_signal.cpp)
set_target_properties(lyapcert_cli PROPERTIES OUTPUT_NAME lyapcert)
target_link_libraries(lyapcert_cli PRIVATE lyapcert::lyapcert CLI11::CLI11)
# src/ for support/allocator.h only: the CLI otherwise uses the public headers.
target_include_directories(lyapcert_cli PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_compile_options(lyapcert_cli PRIVATE ${LYAPCERT_WARNINGS})
