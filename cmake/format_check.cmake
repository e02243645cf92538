# Runs clang-format --dry-run --Werror over the tracked *.h/*.cpp (script mode).
include(${CMAKE_CURRENT_LIST_DIR}/git_files.cmake)
lyapcert_git_files(files "*.h" "*.cpp")
execute_process(COMMAND ${CLANG_FORMAT} --dry-run --Werror ${files}
                WORKING_DIRECTORY ${SOURCE_DIR} RESULT_VARIABLE rc ERROR_VARIABLE diagnostics)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "not formatted as .clang-format says (fix: clang-format -i FILE):\n${diagnostics}")
endif()
