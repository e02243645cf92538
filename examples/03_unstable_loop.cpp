// Example 3: a loop with negative damping is not certified, and says why.
#include <iostream>

#include "lyapcert/certify.h"
#include "lyapcert/simulate.h"

int main() {
  lyapcert::SimulationSpec spec;
  spec.name = "negative_damping";
  spec.stiffness = Eigen::MatrixXd::Constant(1, 1, 4.0);
  spec.damping = Eigen::MatrixXd::Constant(1, 1, -0.1);  // growing oscillation
  spec.initial_error = Eigen::VectorXd::Constant(1, 0.05);
  spec.duration = 40;
  spec.sensor_noise = 1e-3;
  const lyapcert::CertifyResult result =
      lyapcert::Certify(lyapcert::MakeDataset(lyapcert::Simulate(spec)));
  std::cout << result.BriefReport();
  // Success of this example is the honest "no".
  return result.verdict == lyapcert::Verdict::kNotCertified ? 0 : 1;
}
