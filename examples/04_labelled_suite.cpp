// Example 4: the labelled suite as a table — each simulated log, the verdict
// it must get and the verdicts lyapcert gives from positions and from errors.
#include <cstdio>

#include "lyapcert/certify.h"
#include "lyapcert/simulate.h"

int main() {
  int wrong = 0;
  std::printf("%-28s %-14s %-14s %-14s %10s %8s %12s %12s %10s %11s %11s %8s\n", "case", "expected",
              "positions", "errors", "lambda_max", "ratio", "eps_convex", "eps_neural", "cvx_lmax",
              "hinge_opt", "hinge_nn", "above");
  for (const lyapcert::LabelledCase& c : lyapcert::LabelledSuite()) {
    const lyapcert::RawSeries raw = lyapcert::Simulate(c.spec);
    const lyapcert::CertifyResult p = lyapcert::Certify(lyapcert::MakeDataset(raw));
    const lyapcert::CertifyResult e =
        lyapcert::Certify(lyapcert::MakeDataset(lyapcert::ToErrorSeries(raw)));
    double ratio = 0;
    for (const auto& a : p.verification.axes) ratio = std::max(ratio, a.bound_ratio);
    wrong += (p.verdict != c.expected) + (e.verdict != c.expected);
    // The learner against the exact optimum of the same programme (scaled units).
    const double eps_convex = p.convex.epsilon_scaled;
    // The learner's own loss against its exact optimum: how well it optimises.
    const double hinge_opt = p.convex.hinge_optimum;
    const double hinge_nn = p.convex.hinge_learned;
    const double above = hinge_opt > 0 ? 100 * (hinge_nn / hinge_opt - 1) : 0;
    std::printf("%-28s %-14s %-14s %-14s %10.4g %8.3f %12.4g %12.4g %10.4g %11.4g %11.4g %7.2f%%\n",
                c.spec.name.c_str(), std::string(lyapcert::to_string(c.expected)).c_str(),
                std::string(lyapcert::to_string(p.verdict)).c_str(),
                std::string(lyapcert::to_string(e.verdict)).c_str(), p.verification.lambda_max,
                ratio, eps_convex, eps_convex + p.convex.gap_scaled, p.convex.lambda_max, hinge_opt,
                hinge_nn, above);
    for (const lyapcert::CertifyResult* r : {&p, &e}) {
      if (r->verdict != c.expected) std::printf("    why: %s\n", r->verification.reason.c_str());
    }
  }
  std::printf("%d wrong verdicts\n", wrong);
  return wrong == 0 ? 0 : 1;
}
