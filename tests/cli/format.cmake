# Formatting gate: every tracked C++ source and header must be as .clang-format
# leaves it (clang-format from Debian, installed by `make deps`).
find_program(LYAPCERT_CLANG_FORMAT NAMES clang-format clang-format-14)
find_package(Git QUIET)
if(LYAPCERT_CLANG_FORMAT AND GIT_FOUND AND EXISTS ${CMAKE_SOURCE_DIR}/.git)
  add_test(NAME style.clang_format
    COMMAND ${CMAKE_COMMAND} -DCLANG_FORMAT=${LYAPCERT_CLANG_FORMAT} -DGIT=${GIT_EXECUTABLE}
            -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -P ${CMAKE_SOURCE_DIR}/cmake/format_check.cmake)
else()
  message(STATUS "lyapcert: clang-format or a git checkout missing, style.clang_format not registered")
endif()
