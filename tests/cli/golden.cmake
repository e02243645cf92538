# Golden CLI outputs and bad inputs through the real binary.
# A golden file holds the verdict, reasons, claim (Q, lambda, level) and the
# schema's field names (tests/cli/cli_case.py says which, to what tolerance).
# Regenerate: LYAPCERT_UPDATE_GOLDEN=1 ctest -R cli.golden (prints the diff and
# fails), then run again without it to pass.
# Each golden run's certificate (${_out}/<name>.json) is a fixture
# (cert_<name>) for the tests that verify, report or tamper with a certificate.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
set(_case ${Python3_EXECUTABLE} ${CMAKE_CURRENT_LIST_DIR}/cli_case.py)
set(_cli $<TARGET_FILE:lyapcert_cli>)
set(_suite ${CMAKE_SOURCE_DIR}/tests/data/suite)
set(_golden ${CMAKE_SOURCE_DIR}/tests/golden)
set(_out ${CMAKE_BINARY_DIR}/cli-out)
file(MAKE_DIRECTORY ${_out})

# name, expected exit, extra args...
function(lyapcert_golden name exit_code file)
  add_test(NAME cli.golden.${name}
    COMMAND ${_case} --exit ${exit_code} --json ${_out}/${name}.json --golden ${_golden}/${name}.json
            -- ${_cli} certify ${_suite}/${file} --json ${_out}/${name}.json --threads 2 ${ARGN})
  set_tests_properties(cli.golden.${name} PROPERTIES FIXTURES_SETUP cert_${name})
endfunction()

lyapcert_golden(stable_1axis 0 stable_1axis.csv --time time --reference x_ref --state x)
lyapcert_golden(stable_1axis_errors 0 stable_1axis_errors.csv --error x_err)
lyapcert_golden(stable_2axis 0 stable_2axis.csv --reference x_ref,y_ref --state x,y)
lyapcert_golden(unstable_1axis 1 unstable_1axis.csv --reference x_ref --state x)
lyapcert_golden(limit_cycle_1axis 1 limit_cycle_1axis.csv --reference x_ref --state x)
lyapcert_golden(noise_floor 1 noise_floor.csv --reference x_ref --state x)
lyapcert_golden(stable_1axis_lambda 0 stable_1axis.csv --reference x_ref --state x --lambda 0.5)
lyapcert_golden(stable_1axis_convex 0 stable_1axis.csv --reference x_ref --state x --method convex)
lyapcert_golden(unstable_1axis_convex 1 unstable_1axis.csv --reference x_ref --state x --method convex)
lyapcert_golden(stable_1axis_paper 1 stable_1axis.csv --reference x_ref --state x --method paper)

# verify: the certificate re-checks on its own data and refuses a wrong dimension.
add_test(NAME cli.verify.holds
  COMMAND ${_case} --exit 0 --stdout "certificate holds"
          -- ${_cli} verify ${_out}/stable_1axis.json ${_suite}/stable_1axis.csv)
add_test(NAME cli.verify.does_not_hold_on_unstable
  COMMAND ${_case} --exit 1 --stdout "does not hold"
          -- ${_cli} verify ${_out}/stable_1axis.json ${_suite}/unstable_1axis.csv)
add_test(NAME cli.verify.wrong_dimension
  COMMAND ${_case} --exit 2 --stderr "dimension 2 but the data has dimension 4"
          -- ${_cli} verify ${_out}/stable_1axis.json ${_suite}/stable_2axis.csv --reference x_ref,y_ref --state x,y)
add_test(NAME cli.verify.convex_holds
  COMMAND ${_case} --exit 0 --stdout "certificate holds"
          -- ${_cli} verify ${_out}/stable_1axis_convex.json ${_suite}/stable_1axis.csv)
set_tests_properties(cli.verify.holds cli.verify.does_not_hold_on_unstable cli.verify.wrong_dimension
  PROPERTIES FIXTURES_REQUIRED cert_stable_1axis)
set_tests_properties(cli.verify.convex_holds PROPERTIES FIXTURES_REQUIRED cert_stable_1axis_convex)

# Bad inputs: exit 2, a message naming file/line/column, no output file.
set(_bad ${_out}/bad)
file(MAKE_DIRECTORY ${_bad})
file(WRITE ${_bad}/empty.csv "")
file(WRITE ${_bad}/header_only.csv "time,x_ref,x\n")
file(WRITE ${_bad}/not_a_number.csv "time,x_ref,x\n0,0,1\n0.1,0,abc\n0.2,0,1\n")
file(WRITE ${_bad}/unsorted.csv "time,x_ref,x\n0,0,1\n0.2,0,1\n0.1,0,1\n")
file(WRITE ${_bad}/ragged.csv "time,x_ref,x\n0,0,1\n0.1,0\n")
file(WRITE ${_bad}/schema3.json "{\"schema_version\": 3, \"verdict\": \"certified\", \"dimension\": 2}\n")
function(lyapcert_bad name pattern)
  add_test(NAME cli.bad.${name}
    COMMAND ${_case} --exit 2 --stderr "${pattern}" --absent ${_bad}/${name}.out.json
            -- ${_cli} ${ARGN} --json ${_bad}/${name}.out.json)
endfunction()
lyapcert_bad(empty "empty.csv.*empty" certify ${_bad}/empty.csv --reference x_ref --state x)
lyapcert_bad(header_only "header_only.csv.*(no data|too few)" certify ${_bad}/header_only.csv --reference x_ref --state x)
lyapcert_bad(not_a_number "not_a_number.csv:3.*column 'x'.*abc" certify ${_bad}/not_a_number.csv --reference x_ref --state x)
lyapcert_bad(unsorted "unsorted.csv:4.*time" certify ${_bad}/unsorted.csv --reference x_ref --state x)
lyapcert_bad(ragged "ragged.csv:3" certify ${_bad}/ragged.csv --reference x_ref --state x)
lyapcert_bad(unknown_column "column 'nope': no such reference column; available columns: .*'x_ref'" certify ${_suite}/stable_1axis.csv --reference nope --state x)
lyapcert_bad(missing_file "no_such.csv" certify ${_bad}/no_such.csv --reference x_ref --state x)
lyapcert_bad(bad_lambda "lambda" certify ${_suite}/stable_1axis.csv --reference x_ref --state x --lambda -1)
lyapcert_bad(bad_method "method" certify ${_suite}/stable_1axis.csv --reference x_ref --state x --method magic)
lyapcert_bad(bad_resolution "stable_1axis.csv.*column 'resolution': must be a finite step >= 0.*-25" certify ${_suite}/stable_1axis.csv --reference x_ref --state x --resolution -25)
lyapcert_bad(resolution_per_axis "column 'resolution': expected one value or one per axis \\(1\\), got 2" certify ${_suite}/stable_1axis.csv --reference x_ref --state x --resolution 1,2)
add_test(NAME cli.bad.certificate_version
  COMMAND ${_case} --exit 2 --stderr "schema_version 3"
          -- ${_cli} verify ${_bad}/schema3.json ${_suite}/stable_1axis.csv --reference x_ref --state x)
add_test(NAME cli.help
  COMMAND ${_case} --exit 0 --stdout "certify.*verify.*demo" -- ${_cli} --help)

# monitor through the CLI: a finished log replayed as fast as possible.
add_test(NAME cli.monitor.replay_stable
  COMMAND ${_case} --exit 0 --stdout "\"status\":\"certified\"" --stderr "0 alerts"
          -- ${_cli} monitor ${_suite}/stable_1axis.csv --reference x_ref --state x --window 10 --every 2 --replay max)
add_test(NAME cli.monitor.bad_replay
  COMMAND ${_case} --exit 2 "--stderr=--replay.*fast"
          -- ${_cli} monitor ${_suite}/stable_1axis.csv --reference x_ref --state x --replay fast)
