# Fuzz targets (docs/fuzzing.md):
# the CSV reader, the certificate reader, the monitor's row parser and the
# ULog reader (corpus/ulog: `make_ulog_files --corpus`), each
# seeded with a small corpus under tests/fuzz/corpus/<name>.
#
# Every build checks the corpus: without libFuzzer each target is linked with
# replay_main.cpp and `fuzz.<name>.corpus` runs it once over every seed (any
# exception but InputError, a crash or a sanitizer report fails it). With
# LYAPCERT_FUZZ=ON (clang with libclang-rt; `make fuzz` sets it) the library
# is instrumented for coverage, the targets are libFuzzer binaries, and a
# short bounded fuzz run `fuzz.<name>.run` is registered besides.
option(LYAPCERT_FUZZ "Build the fuzz targets with libFuzzer (needs clang and libclang-rt)" OFF)
set(LYAPCERT_FUZZ_TEST_SECONDS 10 CACHE STRING "Length of each fuzz.<name>.run test (LYAPCERT_FUZZ)")
set(LYAPCERT_FUZZ_MUTATIONS 20000 CACHE STRING "Mutated inputs of each fuzz.<name>.mutations test (without libFuzzer)")
if(LYAPCERT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "LYAPCERT_FUZZ needs clang (libFuzzer); configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  target_compile_options(lyapcert PRIVATE -fsanitize=fuzzer-no-link)
endif()

foreach(name csv certificate row_parser ulog)
  set(target fuzz_${name})
  set(corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  add_executable(${target} ${name}_fuzz.cpp)
  target_link_libraries(${target} PRIVATE lyapcert::lyapcert nlohmann_json::nlohmann_json)
  target_include_directories(${target} PRIVATE ${CMAKE_SOURCE_DIR}/src)
  if(LYAPCERT_FUZZ)
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
    # -runs=0: every seed once, no mutation.
    add_test(NAME fuzz.${name}.corpus COMMAND ${target} -runs=0 ${corpus})
    # New inputs go to a corpus in the build tree, never into the source tree.
    set(work ${CMAKE_BINARY_DIR}/fuzz/corpus/${name})
    set(artifacts ${CMAKE_BINARY_DIR}/fuzz/artifacts/${name})
    file(MAKE_DIRECTORY ${work} ${artifacts})
    add_test(NAME fuzz.${name}.run
      COMMAND ${target} -max_total_time=${LYAPCERT_FUZZ_TEST_SECONDS} -rss_limit_mb=2048 -timeout=10
              -print_final_stats=1 -artifact_prefix=${artifacts}/ ${work} ${corpus})
    set_tests_properties(fuzz.${name}.run PROPERTIES LABELS fuzz
      TIMEOUT 300)
  else()
    target_sources(${target} PRIVATE replay_main.cpp)
    add_test(NAME fuzz.${name}.corpus COMMAND ${target} ${corpus})
    # A short bounded fuzz run in every build: seeded mutations of the corpus.
    add_test(NAME fuzz.${name}.mutations COMMAND ${target} --mutate ${LYAPCERT_FUZZ_MUTATIONS} ${corpus})
    set_tests_properties(fuzz.${name}.mutations PROPERTIES LABELS fuzz TIMEOUT 300)
  endif()
  set_tests_properties(fuzz.${name}.corpus PROPERTIES LABELS fuzz TIMEOUT 120)
endforeach()
