// Example 2: a certificate learned on one flight, re-checked on another.
#include <iostream>

#include "lyapcert/certify.h"
#include "lyapcert/input_model.h"
#include "lyapcert/simulate.h"
#include "lyapcert/verify.h"

int main() {
  lyapcert::SimulationSpec spec = lyapcert::DemoSpec();
  const lyapcert::Dataset first = lyapcert::MakeDataset(lyapcert::Simulate(spec));
  const lyapcert::CertifyResult learned = lyapcert::Certify(first);

  spec.seed = 7;  // another flight: other noise and gusts
  const lyapcert::Dataset second = lyapcert::MakeDataset(lyapcert::Simulate(spec));
  // The input (the reference's motion) enters through the learned gain,
  // laid out by input name for the new flight.
  const Eigen::MatrixXd gain =
      lyapcert::GainForInputs(second, learned.input.names, learned.input.gain);
  const lyapcert::Verification check =
      lyapcert::Verify(second, learned.q, learned.lambda, {}, gain);
  std::cout << "learned: " << lyapcert::to_string(learned.verdict)
            << ", on a new flight: " << lyapcert::to_string(check.verdict) << " (" << check.reason
            << ")\n";
  return check.verdict == lyapcert::Verdict::kCertified ? 0 : 1;
}
