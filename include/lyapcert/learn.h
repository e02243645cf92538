// lyapcert — learners propose Q; only the verifier decides (DESIGN.md).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <vector>

#include "lyapcert/scaling.h"

namespace lyapcert {

enum class Optimizer { kGradientDescent, kAdam };

/// Options of the neural learner (Method::kNeural). The network maps a
/// scaled sample ξ̃ to the entries of a lower-triangular L (Softplus on the
/// diagonal); the certificate uses one constant L, the network's mean output
/// over the training inputs (trap 1), normalised and conditioned as
///   Q̃ = (1−δ)·n·LLᵀ/tr(LLᵀ) + δI,  δ = n/max_condition,
/// so tr Q̃ = n and cond(Q̃) ≤ max_condition by construction (traps 2, 6).
struct NeuralOptions {
  std::vector<int> hidden = {32, 32};      ///< widths of the ReLU hidden layers
  int epochs = 300;                        ///< full-batch epochs per restart
  Optimizer optimizer = Optimizer::kAdam;  ///< Adam: see docs/learner.md
  double learning_rate = 1e-2;
  /// Hinge margin γ in max(0, c̃_i + γ), in scaled units.
  double gamma = 1e-2;
  int restarts = 4;  ///< independent initialisations
  /// Most samples fed through the network per epoch (an even stride of the
  /// log); the loss always uses every sample.
  /// The network only defines the mean L̄, so a few hundred evenly spread
  /// inputs suffice; the cost per epoch is O(network_samples·width²).
  int network_samples = 256;
  /// Most samples the hinge loss is evaluated on (an even stride of a longer
  /// log, LossSamples). The learner only searches: the verifier reads every
  /// sample, so a stride costs at most a less tuned Q, never a false claim.
  /// Past ~10⁵ samples the loss of a constant Q̃ barely changes with more.
  int loss_samples = 200000;
  double max_condition = 100;  ///< bound on cond(Q̃) in scaled coordinates
};

/// Options of the reference method (Method::kPaper), DESIGN.md: MLP
/// 2→32→32→3 per axis pair, weights N(0,1), plain gradient descent on the
/// raw data, per-sample Q, the last sample's Q reported, acceptance test.
struct PaperOptions {
  std::vector<int> hidden = {32, 32};
  int epochs = 100;
  double learning_rate = 1e-2;
  double gamma = 1e-4;
  double lambda = 0.1;     ///< 1/s, the reference's fixed rate
  int max_restarts = 100;  ///< tries until one passes the acceptance test
};

/// One training run (one restart).
struct TrainingRun {
  std::uint64_t seed = 0;  ///< the run's sub-seed (SplitMix64 of the seed and the run index)
  /// Neural: epochs + 1 values, loss[e] after e updates (loss[0] at the
  /// initialisation). Paper: one value per epoch, at that epoch's forward
  /// pass. A diverged run's curve stops at the first non-finite value.
  std::vector<double> loss;
  /// Neural: the run's constant Q̃ (learning coordinates), the one with the
  /// lowest loss along the run. Paper: the *physical* Q of the last sample in
  /// the last epoch (the reference's choice). NaN-filled if the run diverged.
  Eigen::MatrixXd q_scaled;
  /// The same Q in physical units, for both methods (neural: ToPhysical(q_scaled)).
  Eigen::MatrixXd q_physical;
  bool accepted = true;   ///< paper: its acceptance test; neural: finite loss
  bool diverged = false;  ///< NaN/Inf appeared
};

struct LearnResult {
  std::vector<TrainingRun> runs;
  /// Samples the loss was evaluated on (neural: at most loss_samples; paper: all).
  Eigen::Index loss_samples = 0;
};

/// Progress callback: fraction done in [0, 1]. Called from the calling thread only.
using ProgressFn = std::function<void(double)>;

/// Trains `restarts` networks with sub-seeds of `seed`, on `threads` threads
/// (0 = all cores); the result does not depend on the thread count.
/// `lambda_scaled` is λ̃ = λ / rate_scale.
[[nodiscard]] LearnResult LearnNeural(const ScaledData& data, double lambda_scaled,
                                      const NeuralOptions& options, std::uint64_t seed, int threads,
                                      const ProgressFn& progress = {});

/// At most `count` samples of `data`, an even stride (all of them when it
/// holds no more): the samples LearnNeural's loss reads.
[[nodiscard]] ScaledData LossSamples(const ScaledData& data, int count);

/// The reference method on the physical (unscaled) data, with the correct
/// Softplus derivative. Runs end at the first accepted restart; each run's
/// q_scaled holds the *physical* Q of the last sample of the last epoch.
[[nodiscard]] LearnResult LearnPaper(const Dataset& data, const PaperOptions& options,
                                     std::uint64_t seed, const ProgressFn& progress = {});

}  // namespace lyapcert
