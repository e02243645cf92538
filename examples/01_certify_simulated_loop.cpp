// Example 1: simulate a closed loop, certify its log, print the summary.
#include <iostream>

#include "lyapcert/certify.h"
#include "lyapcert/simulate.h"

int main() {
  lyapcert::SimulationSpec spec = lyapcert::DemoSpec();
  const lyapcert::Dataset data = lyapcert::MakeDataset(lyapcert::Simulate(spec));

  lyapcert::CertifyOptions options;  // neural learner, lambda chosen from the data
  options.seed = 42;
  const lyapcert::CertifyResult result = lyapcert::Certify(data, options);
  std::cout << result.BriefReport();
  return result.verdict == lyapcert::Verdict::kCertified ? 0 : 1;
}
