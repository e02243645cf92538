# lyapcert_git_files(OUT PATTERN...): the tracked files of SOURCE_DIR that
# match the git pathspecs, as a list (script mode: format_check.cmake and
# tidy_check.cmake; GIT and SOURCE_DIR are their -D arguments).
function(lyapcert_git_files out)
  execute_process(COMMAND ${GIT} ls-files -- ${ARGN}
                  WORKING_DIRECTORY ${SOURCE_DIR} OUTPUT_VARIABLE files RESULT_VARIABLE rc
                  OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "git ls-files failed")
  endif()
  string(REPLACE "\n" ";" files "${files}")
  set(${out} "${files}" PARENT_SCOPE)
endfunction()
