// lyapcert — internal: a small fully connected ReLU network evaluated on a
// batch of columns, with a hand-written backward pass.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <random>
#include <vector>

#include "support/random.h"  // SubSeed

namespace lyapcert::internal {

/// Standard normal draw from a 64-bit generator by Box–Muller, so the
/// sequence is the same with every standard library (std::normal_distribution
/// is implementation-defined).
double StandardNormal(std::mt19937_64& rng);

enum class InitScheme {
  kHeGlorot,        ///< hidden layers N(0, 2/fan_in), output N(0, 2/(fan_in+fan_out))
  kStandardNormal,  ///< every weight N(0, 1) (the reference scripts)
};

/// y = W_L·relu(… relu(W_1 x + b_1) …) + b_L, all parameters in one flat
/// vector: per layer the weights (out x in, column-major), then the biases.
class Mlp {
 public:
  Mlp(int inputs, const std::vector<int>& hidden, int outputs);

  int inputs() const { return layers_.front().in; }
  int outputs() const { return layers_.back().out; }
  Eigen::Index parameter_count() const { return parameter_count_; }

  /// Weights drawn by `scheme`, biases zero.
  Eigen::VectorXd Initialize(InitScheme scheme, std::mt19937_64& rng) const;
  /// Offset of the output layer's bias in the parameter vector.
  Eigen::Index output_bias_offset() const { return layers_.back().bias_offset; }

  /// Buffers for a batch of `batch` columns, allocated once.
  struct Workspace {
    std::vector<Eigen::MatrixXd> activation;  ///< per layer: width x batch
    std::vector<Eigen::MatrixXd> delta;       ///< per layer: ∂loss/∂(pre-activation)
  };
  Workspace MakeWorkspace(Eigen::Index batch) const;

  /// input: inputs x batch. Leaves the output in workspace->activation.back().
  void Forward(const Eigen::VectorXd& params, const Eigen::MatrixXd& input,
               Workspace* workspace) const;
  /// Expects ∂loss/∂output in workspace->delta.back() (after Forward on the
  /// same input); writes ∂loss/∂params into *gradient (resized by caller).
  void Backward(const Eigen::VectorXd& params, const Eigen::MatrixXd& input, Workspace* workspace,
                Eigen::VectorXd* gradient) const;

 private:
  struct Layer {
    int in = 0;
    int out = 0;
    Eigen::Index weight_offset = 0;
    Eigen::Index bias_offset = 0;
  };
  std::vector<Layer> layers_;
  Eigen::Index parameter_count_ = 0;
};

}  // namespace lyapcert::internal
