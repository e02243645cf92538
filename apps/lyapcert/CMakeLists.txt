add_executable(lyapcert_cli main.cpp stop_signal.cpp)
set_target_properties(lyapcert_cli PROPERTIES OUTPUT_NAME lyapcert)
target_link_libraries(lyapcert_cli PRIVATE lyapcert::lyapcert CLI11::CLI11)
target_compile_options(lyapcert_cli PRIVATE ${LYAPCERT_WARNINGS})
