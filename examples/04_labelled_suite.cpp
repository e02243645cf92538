// Example 4: the labelled suite as a table — each simulated log, the verdict
// it must get and the verdicts lyapcert gives in four input modes: from
// positions, from errors alone, from errors with the reference's motion
// given as inputs (--input), and from errors with ė, ë given.
// Exits 1 if any verdict is unsafe: an unstable or noise-floor log
// certified. A stable log called not_certified from positions (a false
// alarm) is counted and printed; docs/labelled-suite.md lists the known one.
#include <cstdio>
#include <string>

#include "lyapcert/certify.h"
#include "lyapcert/simulate.h"

namespace {

std::string Short(lyapcert::Verdict v) {
  switch (v) {
    case lyapcert::Verdict::kCertified:
      return "certified";
    case lyapcert::Verdict::kNotCertified:
      return "not_cert";
    case lyapcert::Verdict::kInconclusive:
      return "inconcl";
    case lyapcert::Verdict::kNotRun:
      break;
  }
  return "-";
}

}  // namespace

int main() {
  using namespace lyapcert;
  std::vector<LabelledCase> suite = LabelledSuite();
  for (LabelledCase& c : ExtendedSuite()) suite.push_back(std::move(c));
  int right = 0, total = 0, unsafe = 0, false_alarms = 0;
  std::printf("%-32s %-10s %-10s %-10s %-10s %-10s %10s %7s %7s\n", "case", "expected", "positions",
              "errors", "err+input", "err+deriv", "lambda_max", "ratio", "input%");
  for (const LabelledCase& c : suite) {
    const SimulatedLog log = SimulateWithTruth(c.spec);
    const Dataset positions = MakeDataset(log.positions);
    const RawSeries errors = ToErrorSeries(log.positions);
    RawSeries with_input = errors;
    const Eigen::Index m = errors.error.cols();
    with_input.input.resize(errors.time.size(), 2 * m);
    with_input.input << log.reference_rate, log.reference_accel;
    RawSeries with_derivatives = errors;
    with_derivatives.error_rate = positions.xi.rightCols(m);
    with_derivatives.error_accel = positions.xi_dot.rightCols(m);
    CertifyOptions options;
    options.cross_check = false;
    const CertifyResult p = Certify(positions, options);
    const CertifyResult e = Certify(MakeDataset(errors), options);
    const CertifyResult ei = Certify(MakeDataset(with_input), options);
    const CertifyResult ed = Certify(MakeDataset(with_derivatives), options);
    double ratio = 0;
    for (const auto& a : p.verification.axes) ratio = std::max(ratio, a.bound_ratio);
    std::printf("%-32s %-10s %-10s %-10s %-10s %-10s %10.4g %7.3f %6.0f%%\n", c.spec.name.c_str(),
                Short(c.expected).c_str(), Short(p.verdict).c_str(), Short(e.verdict).c_str(),
                Short(ei.verdict).c_str(), Short(ed.verdict).c_str(), p.verification.lambda_max,
                ratio, 100 * p.verification.input_explained_share);
    for (const CertifyResult* r : {&p, &e, &ei, &ed}) {
      ++total;
      right += r->verdict == c.expected;
      const bool certified_wrongly =
          r->verdict == Verdict::kCertified && c.expected != Verdict::kCertified;
      const bool alarm_on_stable =
          r == &p && r->verdict == Verdict::kNotCertified && c.expected == Verdict::kCertified;
      unsafe += certified_wrongly;
      false_alarms += alarm_on_stable;
    }
    if (p.verdict != c.expected)
      std::printf("    why (positions): %s\n", p.verification.reason.c_str());
  }
  std::printf(
      "%d of %d verdicts right; %d unsafe (unstable certified); %d false alarms "
      "(stable not_certified from positions)\n",
      right, total, unsafe, false_alarms);
  return unsafe == 0 ? 0 : 1;
}
