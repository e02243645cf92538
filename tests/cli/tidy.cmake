# Static analysis gate: clang-tidy (.clang-tidy) on the units of src/ and apps/
# changed since the merge base with main (a full run: -DLYAPCERT_TIDY_ALL=ON;
# why, and the measured times: cmake/tidy_check.cmake).
option(LYAPCERT_TIDY_ALL "style.clang_tidy checks every unit of src/ and apps/ (slow)" OFF)
find_program(LYAPCERT_RUN_CLANG_TIDY NAMES run-clang-tidy run-clang-tidy-14)
find_package(Git QUIET)
if(LYAPCERT_RUN_CLANG_TIDY AND GIT_FOUND AND EXISTS ${CMAKE_SOURCE_DIR}/.git)
  add_test(NAME style.clang_tidy
    COMMAND ${CMAKE_COMMAND} -DRUN_CLANG_TIDY=${LYAPCERT_RUN_CLANG_TIDY} -DGIT=${GIT_EXECUTABLE}
            -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DJOBS=2
            -DALL=${LYAPCERT_TIDY_ALL} -P ${CMAKE_SOURCE_DIR}/cmake/tidy_check.cmake)
  set_tests_properties(style.clang_tidy PROPERTIES PROCESSORS 2 TIMEOUT 1800)
else()
  message(STATUS "lyapcert: run-clang-tidy or a git checkout missing, style.clang_tidy not registered")
endif()
