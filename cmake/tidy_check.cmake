# Runs clang-tidy (.clang-tidy: bugprone-*, performance-*, functions of at most
# 120 lines) on the project's own translation units in src/ and apps/ (script
# mode, from tests/cli/tidy.cmake).
#
# Which units: a full run of the ~45 units measured 6.0 min CPU, 12.0 min wall
# with -j 2 on the 2-core machine shared with three other builds (≈ 3–4 min
# idle) — too much on top of the build and the suite for `make test`
# (which must stay under ~15 min on a fresh machine, build included). So the
# test checks the units that changed since BASE (git diff BASE, plus the
# working tree; default: the merge base with `main`, else HEAD~1), and
# `-DLYAPCERT_TIDY_ALL=ON` at configure time checks all of them.
cmake_minimum_required(VERSION 3.22)  # script mode: IN_LIST and the other new policies
include(${CMAKE_CURRENT_LIST_DIR}/git_files.cmake)
lyapcert_git_files(all "src/*.cpp" "apps/*.cpp")
if(ALL)
  set(files ${all})
else()
  execute_process(COMMAND ${GIT} merge-base HEAD main WORKING_DIRECTORY ${SOURCE_DIR}
                  OUTPUT_VARIABLE base RESULT_VARIABLE rc OUTPUT_STRIP_TRAILING_WHITESPACE
                  ERROR_QUIET)
  if(NOT rc EQUAL 0 OR base STREQUAL "")
    set(base HEAD~1)
  endif()
  execute_process(COMMAND ${GIT} rev-parse HEAD WORKING_DIRECTORY ${SOURCE_DIR}
                  OUTPUT_VARIABLE head OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(base STREQUAL head)
    set(base HEAD~1)  # on main itself: the last commit's units
  endif()
  execute_process(COMMAND ${GIT} diff --name-only ${base} -- "src/*.cpp" "apps/*.cpp"
                  WORKING_DIRECTORY ${SOURCE_DIR} OUTPUT_VARIABLE changed
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  string(REPLACE "\n" ";" changed "${changed}")
  set(files "")
  foreach(f ${changed})
    if(f IN_LIST all)
      list(APPEND files ${f})
    endif()
  endforeach()
endif()
# Units outside the compilation database (tools built only by tests) are skipped.
file(READ ${BUILD_DIR}/compile_commands.json database)
set(checked "")
foreach(f ${files})
  string(FIND "${database}" "${SOURCE_DIR}/${f}\"" at)
  if(NOT at EQUAL -1)
    list(APPEND checked ${SOURCE_DIR}/${f})
  endif()
endforeach()
list(LENGTH checked count)
message(STATUS "clang-tidy on ${count} unit(s)")
if(count EQUAL 0)
  return()
endif()
execute_process(COMMAND ${RUN_CLANG_TIDY} -quiet -p ${BUILD_DIR} -j ${JOBS} ${checked}
                WORKING_DIRECTORY ${SOURCE_DIR} RESULT_VARIABLE rc OUTPUT_VARIABLE out
                ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "clang-tidy found problems (.clang-tidy):\n${out}\n${err}")
endif()
