# A certificate cannot certify itself (docs/certificate.md): `verify` judges
# with its own thresholds, whatever the file records.
set(_cert_out ${CMAKE_BINARY_DIR}/cli-out/certificate)
file(MAKE_DIRECTORY ${_cert_out})
set(_tamper ${Python3_EXECUTABLE} ${CMAKE_CURRENT_LIST_DIR}/tamper.py)

# An unstable log's certificate with the thresholds relaxed in the JSON.
add_test(NAME cli.certificate.relax_thresholds
  COMMAND ${_tamper} ${_out}/unstable_1axis.json ${_cert_out}/relaxed.json
          options/verify/max_bound_ratio=1e9 options/verify/violation_budget=0.99
          options/verify/min_signal_to_noise=0 options/verify/max_condition=1e300)
set_tests_properties(cli.certificate.relax_thresholds PROPERTIES FIXTURES_SETUP cert_relaxed
  FIXTURES_REQUIRED cert_unstable_1axis)
# The thresholds are covered by the digest: the edit is reported as an
# alteration (exit 2). With the digest re-stamped (as anyone can), the
# verifier's thresholds still decide: certificate_test.RelaxedThresholds...
add_test(NAME cli.certificate.relaxed_thresholds_still_fail
  COMMAND ${_case} --exit 2 --stderr "relaxed.json.*altered.*options/verify no longer matches its digest"
          -- ${_cli} verify ${_cert_out}/relaxed.json ${_suite}/unstable_1axis.csv)
set_tests_properties(cli.certificate.relaxed_thresholds_still_fail PROPERTIES FIXTURES_REQUIRED cert_relaxed)
# The verifier's thresholds come from its own command line.
add_test(NAME cli.certificate.verify_flags
  COMMAND ${_case} --exit 0 --stdout "holds.*violation budget 0.1,.*violation budget: issued with 0.05, judged with 0.1 \\(looser here\\)"
          -- ${_cli} verify ${_out}/stable_1axis.json ${_suite}/stable_1axis.csv --violation-budget 0.1)
add_test(NAME cli.certificate.bad_threshold_flag
  COMMAND ${_case} --exit 2 --stderr "confidence.*must be in \\(0, 1\\)"
          -- ${_cli} verify ${_out}/stable_1axis.json ${_suite}/stable_1axis.csv --confidence 1.5)

# The digest: an edited Q, lambda or level, a field added afterwards or the
# digest removed is reported as altered (exit 2, naming the fields).
function(lyapcert_altered name pattern)
  add_test(NAME cli.certificate.altered.${name}.setup
    COMMAND ${_tamper} ${_out}/stable_1axis.json ${_cert_out}/${name}.json ${ARGN})
  set_tests_properties(cli.certificate.altered.${name}.setup PROPERTIES FIXTURES_SETUP cert_${name}
    FIXTURES_REQUIRED cert_stable_1axis)
  add_test(NAME cli.certificate.altered.${name}
    COMMAND ${_case} --exit 2 --stderr "${name}.json[:,] ${pattern}"
            -- ${_cli} verify ${_cert_out}/${name}.json ${_suite}/stable_1axis.csv)
  set_tests_properties(cli.certificate.altered.${name} PROPERTIES FIXTURES_REQUIRED cert_${name})
endfunction()
lyapcert_altered(q "certificate altered since it was issued: Q no longer matches its digest" Q/0/0=2.5)
lyapcert_altered(lambda "certificate altered since it was issued: lambda no longer matches" lambda=0.1)
lyapcert_altered(level "certificate altered since it was issued: level no longer matches" level=1e-9)
lyapcert_altered(q_and_level "certificate altered since it was issued: Q, level no longer match their digest"
  Q/1/1=1 level=1)
lyapcert_altered(input_gain "certificate altered since it was issued: input_model/B no longer matches" "input_model/B=[[0.0],[1.0]]")
lyapcert_altered(value "certificate altered since it was issued: the digest's value no longer matches" digest/value="00")
lyapcert_altered(no_digest "column 'digest': missing" digest=DELETE)
# Re-saving without any change (another JSON writer's spacing) is not an alteration.
add_test(NAME cli.certificate.resaved.setup
  COMMAND ${_tamper} ${_out}/stable_1axis.json ${_cert_out}/resaved.json)
set_tests_properties(cli.certificate.resaved.setup PROPERTIES FIXTURES_SETUP cert_resaved
  FIXTURES_REQUIRED cert_stable_1axis)
add_test(NAME cli.certificate.resaved_holds
  COMMAND ${_case} --exit 0 --stdout "certificate holds"
          -- ${_cli} verify ${_cert_out}/resaved.json ${_suite}/stable_1axis.csv)
set_tests_properties(cli.certificate.resaved_holds PROPERTIES FIXTURES_REQUIRED cert_resaved)

# Crashes that are now located exit-2 messages: a number beyond double range
# in Q (was an uncaught nlohmann out_of_range, SIGABRT) for verify and report;
# an integer that wrapped to 1 when read as int.
function(lyapcert_bad_certificate name pattern)
  add_test(NAME cli.certificate.bad.${name}.setup
    COMMAND ${_tamper} ${_out}/stable_1axis.json ${_cert_out}/${name}.json ${ARGN})
  set_tests_properties(cli.certificate.bad.${name}.setup PROPERTIES FIXTURES_SETUP cert_bad_${name}
    FIXTURES_REQUIRED cert_stable_1axis)
  add_test(NAME cli.certificate.bad.${name}.verify
    COMMAND ${_case} --exit 2 --stderr "${name}.json${pattern}"
            -- ${_cli} verify ${_cert_out}/${name}.json ${_suite}/stable_1axis.csv)
  add_test(NAME cli.certificate.bad.${name}.report
    COMMAND ${_case} --exit 2 --stderr "${name}.json${pattern}" --absent ${_cert_out}/${name}.html
            -- ${_cli} report ${_cert_out}/${name}.json ${_suite}/stable_1axis.csv -o ${_cert_out}/${name}.html)
  set_tests_properties(cli.certificate.bad.${name}.verify cli.certificate.bad.${name}.report
    PROPERTIES FIXTURES_REQUIRED cert_bad_${name})
endfunction()
lyapcert_bad_certificate(q_overflow ":[0-9]+: column [0-9]+: not valid JSON: number overflow parsing '1e400'"
  "TEXT=\"Q\": [=>\"Q\": [1e400, ")
lyapcert_bad_certificate(schema_wraps ", column 'schema_version': integer 4294967297 out of range"
  schema_version=4294967297)
lyapcert_bad_certificate(deep ":1: column [0-9]+: nested deeper than 64"
  "TEXT={=>{\"x\": [[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]],")
add_test(NAME cli.certificate.bad.endless
  COMMAND ${_case} --exit 2 --stderr "/dev/zero: larger than 64 MiB"
          -- ${_cli} verify /dev/zero ${_suite}/stable_1axis.csv)

# `report` re-verifies the certificate on the log it draws with this
# verifier's thresholds (defaults or verify's flags) and shows that verdict,
# not the file's; its exit code is verify's. The stable log's certificate on
# the unstable log: a red page that says it does not hold.
add_test(NAME cli.report.rejected_on_other_log
  COMMAND ${_case} --exit 1
          --stdout "certificate does not hold on [^\n]*unstable_1axis.csv: not_certified.*the certificate file claims: certified"
          --file-matches ${_cert_out}/rejected.html "\"verification\":\\{\"verdict\":\"not_certified\",\"holds\":false,.*\"issued_verdict\":\"certified\""
          -- ${_cli} report ${_out}/stable_1axis.json ${_suite}/unstable_1axis.csv -o ${_cert_out}/rejected.html)
add_test(NAME cli.report.holds_on_its_log
  COMMAND ${_case} --exit 0 --stdout "certificate holds on [^\n]*stable_1axis.csv: certified"
          --file-matches ${_cert_out}/holds.html "\"verification\":\\{\"verdict\":\"certified\",\"holds\":true,.*\"threshold_differences\":\\[\\]"
          -- ${_cli} report ${_out}/stable_1axis.json ${_suite}/stable_1axis.csv -o ${_cert_out}/holds.html)
add_test(NAME cli.report.verify_flags
  COMMAND ${_case} --exit 1 --stdout "certificate does not hold"
          --file-matches ${_cert_out}/strict.html "\"max_bound_ratio\":0.001,.*\"threshold_differences\":\\[\"max bound ratio: issued with 0.8, judged with 0.001 \\(stricter here\\)\"\\]"
          -- ${_cli} report ${_out}/stable_1axis.json ${_suite}/stable_1axis.csv --max-bound-ratio 0.001 -o ${_cert_out}/strict.html)
add_test(NAME cli.report.bad_threshold_flag
  COMMAND ${_case} --exit 2 --stderr "confidence.*must be in \\(0, 1\\)" --absent ${_cert_out}/bad_flag.html
          -- ${_cli} report ${_out}/stable_1axis.json ${_suite}/stable_1axis.csv --confidence 1.5 -o ${_cert_out}/bad_flag.html)
set_tests_properties(cli.certificate.verify_flags cli.certificate.bad_threshold_flag
  cli.report.rejected_on_other_log cli.report.holds_on_its_log cli.report.verify_flags
  cli.report.bad_threshold_flag PROPERTIES FIXTURES_REQUIRED cert_stable_1axis)
