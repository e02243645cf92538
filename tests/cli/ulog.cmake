# PX4 ULog input (docs/data.md, "PX4 ULog input"): files written by the
# test writer (tests/ulog), certified as their CSV equivalent, listed,
# malformed, and cross-checked against the independent @foxglove/ulog.
add_executable(make_ulog_files ${CMAKE_SOURCE_DIR}/tests/ulog/make_ulog_files.cpp)
target_link_libraries(make_ulog_files PRIVATE lyapcert::lyapcert)
target_include_directories(make_ulog_files PRIVATE ${CMAKE_SOURCE_DIR}/tests)
set(_ulog ${CMAKE_BINARY_DIR}/cli-out/ulog)
add_test(NAME cli.ulog.files COMMAND make_ulog_files ${_ulog})
set_tests_properties(cli.ulog.files PROPERTIES FIXTURES_SETUP ulog_files)
set(_alt_flags --reference vehicle_local_position_setpoint.z --state vehicle_local_position.z
    --reference-rate vehicle_local_position_setpoint.vz
    --reference-accel vehicle_local_position_setpoint.acceleration[2] --threads 2)

function(lyapcert_ulog_test name)
  add_test(NAME cli.ulog.${name} COMMAND ${ARGN})
  set_tests_properties(cli.ulog.${name} PROPERTIES FIXTURES_REQUIRED ulog_files)
endfunction()

# The .ulg certifies exactly as its CSV equivalent (same verdict, Q, lambda).
lyapcert_ulog_test(certify_ulg
  ${_case} --exit 0 --json ${_ulog}/altitude_ulg.json
  -- ${_cli} certify ${_ulog}/altitude.ulg ${_alt_flags} --json ${_ulog}/altitude_ulg.json)
lyapcert_ulog_test(certify_csv
  ${_case} --exit 0 --json ${_ulog}/altitude_csv.json
  -- ${_cli} certify ${_ulog}/altitude.csv --time time ${_alt_flags} --json ${_ulog}/altitude_csv.json)
set_tests_properties(cli.ulog.certify_ulg PROPERTIES FIXTURES_SETUP ulog_cert)
set_tests_properties(cli.ulog.certify_csv PROPERTIES FIXTURES_SETUP ulog_cert)
lyapcert_ulog_test(same_as_csv
  ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tests/ulog/same_certificate.py
  ${_ulog}/altitude_ulg.json ${_ulog}/altitude_csv.json)
set_tests_properties(cli.ulog.same_as_csv PROPERTIES FIXTURES_REQUIRED "ulog_files;ulog_cert")
lyapcert_ulog_test(verify
  ${_case} --exit 0 --stdout "certificate holds.*sha256 matches"
  -- ${_cli} verify ${_ulog}/altitude_ulg.json ${_ulog}/altitude.ulg)
lyapcert_ulog_test(report
  ${_case} --exit 0 --stdout "report: "
  -- ${_cli} report ${_ulog}/altitude_ulg.json ${_ulog}/altitude.ulg -o ${_ulog}/altitude.html)
set_tests_properties(cli.ulog.verify cli.ulog.report PROPERTIES FIXTURES_REQUIRED "ulog_files;ulog_cert")
lyapcert_ulog_test(monitor_replay
  ${_case} --exit 0 --stdout "\"status\""
  -- ${_cli} monitor ${_ulog}/altitude.ulg --replay max --window 20 --every 10
     --reference vehicle_local_position_setpoint.z --state vehicle_local_position.z --threads 2)

# Listing and errors. (A ";" in a pattern would split the CMake argument:
# "." stands for it.)
lyapcert_ulog_test(topics
  ${_case} --exit 0
           --stdout "acceleration\\[0..2\\] float.*esc\\[1\\].rpm int32_t.*sensor_accel\\[1\\]: 40 messages.*dropouts: 1 \\(0.100 s lost.*appended data: 1 part \\(1 cut-off message skipped\\)"
  -- ${_cli} topics ${_ulog}/features.ulg)
lyapcert_ulog_test(topics_json
  ${_case} --exit 0 --stdout "\"prefix\": \"sensor_accel\\[1\\]\""
  -- ${_cli} topics ${_ulog}/features.ulg --json)
lyapcert_ulog_test(unknown_topic
  ${_case} --exit 2 --stderr "features.ulg, column 'nope.z': no topic 'nope' in the log. topics: 'vehicle_local_position', "
           --absent ${_ulog}/unknown_topic.json
  -- ${_cli} certify ${_ulog}/features.ulg --reference vehicle_local_position_setpoint.z --state nope.z
     --json ${_ulog}/unknown_topic.json)
lyapcert_ulog_test(unknown_field
  ${_case} --exit 2 --stderr "topic 'vehicle_local_position' has no field 'zz' \\(for 'vehicle_local_position.zz'\\). its fields: 'timestamp', 'x'"
           --absent ${_ulog}/unknown_field.json
  -- ${_cli} certify ${_ulog}/features.ulg --reference vehicle_local_position_setpoint.z
     --state vehicle_local_position.zz --json ${_ulog}/unknown_field.json)
foreach(bad truncated_header truncated bad_magic bad_version)
  set(_expect_truncated_header "truncated ULog file: 10 bytes, the header alone needs 16")
  set(_expect_truncated "byte [0-9]+, message [0-9]+ \\('.'\\): truncated file")
  set(_expect_bad_magic "byte 0: not a ULog file: wrong magic bytes 55 4c 6f 58 01 12 35")
  set(_expect_bad_version "byte 7: unsupported ULog version 9")
  lyapcert_ulog_test(${bad}
    ${_case} --exit 2 --stderr "${bad}.ulg: ${_expect_${bad}}" --absent ${_ulog}/${bad}.json
    -- ${_cli} certify ${_ulog}/${bad}.ulg --reference vehicle_local_position_setpoint.z
       --state vehicle_local_position.z --json ${_ulog}/${bad}.json)
endforeach()

# Cross-check: @foxglove/ulog (npm, installed with the report's modules)
# reads the same files; every field of every message must agree with
# `lyapcert topics --dump`. Skipped (exit 77) when the module is missing.
find_program(LYAPCERT_NODE node)
get_property(_ulog_modules GLOBAL PROPERTY LYAPCERT_REPORT_NODE_MODULES)
if(LYAPCERT_NODE)
  foreach(file features altitude)
    lyapcert_ulog_test(crosscheck_${file}
      sh -c "\"$0\" topics --dump \"$1\" > \"$1.dump.json\" && NODE_PATH=\"$2\" \"$3\" \"$4\" \"$1\" \"$1.dump.json\""
         ${_cli} ${_ulog}/${file}.ulg ${_ulog_modules} ${LYAPCERT_NODE}
         ${CMAKE_SOURCE_DIR}/tests/ulog/crosscheck.js)
    set_tests_properties(cli.ulog.crosscheck_${file} PROPERTIES SKIP_RETURN_CODE 77)
  endforeach()
endif()
