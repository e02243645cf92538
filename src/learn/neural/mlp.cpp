// lyapcert — internal ReLU network (see mlp.h).
#include "learn/neural/mlp.h"

#include <Eigen/Dense>
#include <cmath>
#include <cstdlib>

namespace lyapcert::internal {

double StandardNormal(std::mt19937_64& rng) {
  // u1 in (0, 1], u2 in [0, 1): 53 random bits each; the sine variate is
  // not used (the initialisations of a seed stay as they were).
  const double u1 = (static_cast<double>(Bits53(rng)) + 1.0) * kUnit53;
  const double u2 = static_cast<double>(Bits53(rng)) * kUnit53;
  return BoxMuller(u1, u2).first;
}

Mlp::Mlp(int inputs, const std::vector<int>& hidden, int outputs) {
  if (inputs < 1 || outputs < 1) std::abort();
  int in = inputs;
  std::vector<int> widths = hidden;
  widths.push_back(outputs);
  for (int out : widths) {
    if (out < 1) std::abort();  // options are validated before
    Layer layer;
    layer.in = in;
    layer.out = out;
    layer.weight_offset = parameter_count_;
    layer.bias_offset = parameter_count_ + static_cast<Eigen::Index>(in) * out;
    parameter_count_ = layer.bias_offset + out;
    layers_.push_back(layer);
    in = out;
  }
}

Eigen::VectorXd Mlp::Initialize(InitScheme scheme, std::mt19937_64& rng) const {
  Eigen::VectorXd params = Eigen::VectorXd::Zero(parameter_count_);
  for (std::size_t l = 0; l < layers_.size(); ++l) {
    const Layer& layer = layers_[l];
    double sigma = 1.0;
    if (scheme == InitScheme::kHeGlorot) {
      const bool output = l + 1 == layers_.size();
      // He for ReLU layers keeps the activation variance; Glorot for the
      // linear output layer.
      sigma = output ? std::sqrt(2.0 / (layer.in + layer.out)) : std::sqrt(2.0 / layer.in);
    }
    const Eigen::Index count = static_cast<Eigen::Index>(layer.in) * layer.out;
    for (Eigen::Index k = 0; k < count; ++k) {
      params(layer.weight_offset + k) = sigma * StandardNormal(rng);
    }
  }
  return params;
}

Mlp::Workspace Mlp::MakeWorkspace(Eigen::Index batch) const {
  Workspace workspace;
  for (const Layer& layer : layers_) {
    workspace.activation.emplace_back(layer.out, batch);
    workspace.delta.emplace_back(layer.out, batch);
  }
  return workspace;
}

void Mlp::Forward(const Eigen::VectorXd& params, const Eigen::MatrixXd& input,
                  Workspace* workspace) const {
  const Eigen::MatrixXd* previous = &input;
  for (std::size_t l = 0; l < layers_.size(); ++l) {
    const Layer& layer = layers_[l];
    const Eigen::Map<const Eigen::MatrixXd> weight(params.data() + layer.weight_offset, layer.out,
                                                   layer.in);
    const Eigen::Map<const Eigen::VectorXd> bias(params.data() + layer.bias_offset, layer.out);
    Eigen::MatrixXd& a = workspace->activation[l];
    a.noalias() = weight * (*previous);
    a.colwise() += bias;
    if (l + 1 < layers_.size()) a = a.cwiseMax(0.0);
    previous = &a;
  }
}

void Mlp::Backward(const Eigen::VectorXd& params, const Eigen::MatrixXd& input,
                   Workspace* workspace, Eigen::VectorXd* gradient) const {
  for (std::size_t l = layers_.size(); l-- > 0;) {
    const Layer& layer = layers_[l];
    const Eigen::MatrixXd& previous = l == 0 ? input : workspace->activation[l - 1];
    const Eigen::MatrixXd& delta = workspace->delta[l];
    Eigen::Map<Eigen::MatrixXd> d_weight(gradient->data() + layer.weight_offset, layer.out,
                                         layer.in);
    Eigen::Map<Eigen::VectorXd> d_bias(gradient->data() + layer.bias_offset, layer.out);
    d_weight.noalias() = delta * previous.transpose();
    d_bias.noalias() = delta.rowwise().sum();
    if (l > 0) {
      const Eigen::Map<const Eigen::MatrixXd> weight(params.data() + layer.weight_offset, layer.out,
                                                     layer.in);
      Eigen::MatrixXd& below = workspace->delta[l - 1];
      below.noalias() = weight.transpose() * delta;
      // ReLU: the derivative is 1 where the unit was active (taken as 0 at the kink).
      below = (previous.array() > 0.0).select(below, 0.0);
    }
  }
}

}  // namespace lyapcert::internal
