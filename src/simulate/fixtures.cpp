#include "simulate/fixtures.h"

#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "lyapcert/error.h"

namespace lyapcert::internal {
namespace {

SimulationSpec SecondOrder(std::string name, double omega, double zeta) {
  SimulationSpec spec;
  spec.name = std::move(name);
  spec.axes = {"x"};
  spec.stiffness = Eigen::MatrixXd::Constant(1, 1, omega * omega);
  spec.damping = Eigen::MatrixXd::Constant(1, 1, 2 * zeta * omega);
  spec.duration = 20;
  spec.sample_period = 0.01;
  return spec;
}

}  // namespace

std::vector<Fixture> Fixtures() {
  std::vector<Fixture> fixtures;
  {
    SimulationSpec s = SecondOrder("stable_1axis", 2.0, 0.7);
    s.initial_error = Eigen::VectorXd::Constant(1, 0.5);
    s.steps = {{2, 0, 1.0}, {8, 0, -1.5}, {14, 0, 1.0}};
    s.sensor_noise = 0.005;
    s.disturbance = 0.05;
    s.disturbance_bandwidth = 2.0;
    s.seed = 501;
    fixtures.push_back({"stable_1axis.csv", s, false, Verdict::kCertified,
                        "omega_n 2 rad/s, zeta 0.7, three steps, noise 5 mm, gusts; 100 Hz, 20 s"});
  }
  {
    SimulationSpec s = SecondOrder("stable_1axis_errors", 2.0, 0.7);
    s.initial_error = Eigen::VectorXd::Constant(1, 0.5);
    s.steps = {{2, 0, 1.0}, {8, 0, -1.5}, {14, 0, 1.0}};
    s.sensor_noise = 0.005;
    s.disturbance = 0.05;
    s.disturbance_bandwidth = 2.0;
    s.seed = 502;
    fixtures.push_back({"stable_1axis_errors.csv", s, true, Verdict::kCertified,
                        "as stable_1axis (another seed), written as errors x_err = r - x"});
  }
  {
    SimulationSpec s = SecondOrder("unstable_1axis", 2.0, -0.05);
    s.initial_error = Eigen::VectorXd::Constant(1, 0.1);
    s.sensor_noise = 0.005;
    s.seed = 503;
    fixtures.push_back({"unstable_1axis.csv", s, false, Verdict::kNotCertified,
                        "negative damping, growth 0.1 1/s: oscillation growing 0.1 -> 0.74"});
  }
  {
    SimulationSpec s = SecondOrder("limit_cycle_1axis", 2.0, 0.0);
    s.limit_cycle_amplitude = 0.5;
    s.limit_cycle_gain = 0.8;
    s.initial_error = Eigen::VectorXd::Constant(1, 0.05);
    s.duration = 30;
    s.sample_period = 0.02;
    s.sensor_noise = 0.005;
    s.seed = 504;
    fixtures.push_back({"limit_cycle_1axis.csv", s, false, Verdict::kNotCertified,
                        "van der Pol, mu 0.8 1/s, amplitude 1; 50 Hz, 30 s"});
  }
  {
    SimulationSpec s = SecondOrder("noise_floor", 2.0, 0.7);
    s.sensor_noise = 0.01;
    s.seed = 505;
    fixtures.push_back({"noise_floor.csv", s, false, Verdict::kInconclusive,
                        "stable loop at rest: no initial error, no steps, no gusts, noise 1 cm"});
  }
  {
    SimulationSpec s;
    s.name = "stable_2axis";
    s.axes = {"x", "y"};
    s.stiffness = (Eigen::MatrixXd(2, 2) << 4.0, 1.0, 0.5, 3.0).finished();
    s.damping = (Eigen::MatrixXd(2, 2) << 2.6, 0.4, 0.2, 2.2).finished();
    s.duration = 20;
    s.sample_period = 0.02;
    s.initial_error = (Eigen::VectorXd(2) << 0.5, -0.3).finished();
    s.steps = {{3, 0, 1.0}, {8, 1, -1.0}, {13, 0, -1.5}, {16, 1, 1.0}};
    s.sensor_noise = 0.004;
    s.disturbance = 0.05;
    s.disturbance_bandwidth = 2.0;
    s.seed = 506;
    fixtures.push_back({"stable_2axis.csv", s, false, Verdict::kCertified,
                        "two coupled stable axes (off-diagonal K and D); 50 Hz, 20 s"});
  }
  return fixtures;
}

void WriteFixtures(const std::string& directory) {
  const std::string manifest_path = directory + "/expected.csv";
  std::ofstream manifest(manifest_path, std::ios::binary | std::ios::trunc);
  if (!manifest) throw InputError(manifest_path, 0, "", "cannot open the file for writing");
  manifest << "file,mode,expected,description\n";
  for (const Fixture& fixture : Fixtures()) {
    const RawSeries positions = Simulate(fixture.spec);
    WriteCsv(fixture.error_mode ? ToErrorSeries(positions) : positions,
             directory + "/" + fixture.file);
    manifest << fixture.file << ',' << (fixture.error_mode ? "errors" : "positions") << ','
             << to_string(fixture.expected) << ",\"" << fixture.description << "\"\n";
  }
  manifest.close();
  if (!manifest) throw InputError(manifest_path, 0, "", "writing the file failed");
}

}  // namespace lyapcert::internal
