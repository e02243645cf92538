# A certificate cannot certify itself (docs/certificate.md): `verify` judges
# with its own thresholds, whatever the file records.
set(_cert_out ${CMAKE_BINARY_DIR}/cli-out/certificate)
file(MAKE_DIRECTORY ${_cert_out})
set(_tamper ${Python3_EXECUTABLE} ${CMAKE_CURRENT_LIST_DIR}/tamper.py)

# An unstable log's certificate with the thresholds relaxed in the JSON.
add_test(NAME cli.certificate.relax_thresholds
  COMMAND ${_tamper} ${_golden}/unstable_1axis.json ${_cert_out}/relaxed.json
          options/verify/max_bound_ratio=1e9 options/verify/violation_budget=0.99
          options/verify/min_signal_to_noise=0 options/verify/max_condition=1e300)
set_tests_properties(cli.certificate.relax_thresholds PROPERTIES FIXTURES_SETUP cert_relaxed)
add_test(NAME cli.certificate.relaxed_thresholds_still_fail
  COMMAND ${_case} --exit 1 --stdout "does not hold.*issued with 1e\\+09, judged with 0.5 \\(stricter here\\)"
          -- ${_cli} verify ${_cert_out}/relaxed.json ${_suite}/unstable_1axis.csv)
set_tests_properties(cli.certificate.relaxed_thresholds_still_fail PROPERTIES FIXTURES_REQUIRED cert_relaxed)
# The verifier's thresholds come from its own command line.
add_test(NAME cli.certificate.verify_flags
  COMMAND ${_case} --exit 0 --stdout "holds.*violation budget 0.1,.*violation budget: issued with 0.05, judged with 0.1 \\(looser here\\)"
          -- ${_cli} verify ${_golden}/stable_1axis.json ${_suite}/stable_1axis.csv --violation-budget 0.1)
add_test(NAME cli.certificate.bad_threshold_flag
  COMMAND ${_case} --exit 2 --stderr "confidence.*must be in \\(0, 1\\)"
          -- ${_cli} verify ${_golden}/stable_1axis.json ${_suite}/stable_1axis.csv --confidence 1.5)
