// lyapcert — internal training objectives (see objectives.h).
#include "learn/neural/objectives.h"

#include <Eigen/Dense>
#include <cmath>
#include <cstdlib>

namespace lyapcert::internal {
namespace {

// Softplus(x) = log(1 + eˣ) without overflow for large |x|.
template <typename Derived>
auto Softplus(const Eigen::ArrayBase<Derived>& x) {
  return x.max(0.0) + (-x.abs()).exp().log1p();
}

// Softplus'(x) = σ(x) = 1/(1 + e⁻ˣ); e⁻ˣ = inf gives 0, no NaN.
template <typename Derived>
auto Sigmoid(const Eigen::ArrayBase<Derived>& x) {
  return 1.0 / (1.0 + (-x).exp());
}

}  // namespace

std::vector<std::pair<int, int>> TriangleOrder(int n) {
  std::vector<std::pair<int, int>> order;
  for (int j = 0; j < n; ++j) order.emplace_back(j, j);
  for (int k = 0; k < n; ++k) {
    for (int j = k + 1; j < n; ++j) order.emplace_back(j, k);
  }
  return order;
}

// ---------------------------------------------------------------- hinge

HingeObjective::HingeObjective(const Eigen::MatrixXd& xi, const Eigen::MatrixXd& xi_dot,
                               double lambda, double gamma)
    : n_(static_cast<int>(xi.cols())), gamma_(gamma), order_(TriangleOrder(n_)) {
  if (xi.rows() != xi_dot.rows() || xi.cols() != xi_dot.cols() || xi.rows() == 0) std::abort();
  const Eigen::MatrixXd w = 2.0 * xi_dot + lambda * xi;
  features_.resize(xi.rows(), static_cast<Eigen::Index>(order_.size()));
  for (std::size_t t = 0; t < order_.size(); ++t) {
    const auto [j, k] = order_[t];
    if (j == k) {
      features_.col(t) = xi.col(j).cwiseProduct(w.col(j));
    } else {
      features_.col(t) = xi.col(j).cwiseProduct(w.col(k)) + xi.col(k).cwiseProduct(w.col(j));
    }
  }
  v_.resize(features_.cols());
  dv_.resize(features_.cols());
  c_.resize(features_.rows());
  mask_.resize(features_.rows());
}

double HingeObjective::Evaluate(const Eigen::MatrixXd& q, Eigen::MatrixXd* gradient) {
  if (q.rows() != n_ || q.cols() != n_) std::abort();
  for (std::size_t t = 0; t < order_.size(); ++t) v_(t) = q(order_[t].first, order_[t].second);
  c_.noalias() = features_ * v_;
  c_.array() += gamma_;
  const double samples = static_cast<double>(c_.size());
  const double loss = c_.array().max(0.0).sum() / samples;
  if (gradient != nullptr) {
    // Subgradient 0 at the kink c_i + γ = 0.
    mask_ = (c_.array() > 0.0).cast<double>();
    dv_.noalias() = features_.transpose() * mask_;
    dv_ /= samples;
    gradient->resize(n_, n_);
    for (std::size_t t = 0; t < order_.size(); ++t) {
      const auto [j, k] = order_[t];
      if (j == k) {
        (*gradient)(j, j) = dv_(t);
      } else {
        // v_t multiplies both Q_jk and Q_kj: each gets half.
        (*gradient)(j, k) = (*gradient)(k, j) = 0.5 * dv_(t);
      }
    }
  }
  return loss;
}

// ---------------------------------------------------------------- neural

NeuralObjective::NeuralObjective(const Eigen::MatrixXd& network_inputs, const Eigen::MatrixXd& xi,
                                 const Eigen::MatrixXd& xi_dot, double lambda, double gamma,
                                 const std::vector<int>& hidden, double max_condition)
    : n_(static_cast<int>(xi.cols())),
      delta_(static_cast<double>(n_) / max_condition),
      mlp_(n_, hidden, n_ * (n_ + 1) / 2),
      inputs_(network_inputs.transpose()),
      hinge_(xi, xi_dot, lambda, gamma),
      order_(TriangleOrder(n_)) {
  if (network_inputs.cols() != n_ || network_inputs.rows() == 0) std::abort();
  if (!(delta_ > 0.0 && delta_ <= 1.0)) std::abort();  // max_condition >= n, validated before
  workspace_ = mlp_.MakeWorkspace(inputs_.cols());
  sigmoid_.resize(n_, inputs_.cols());
  l_ = Eigen::MatrixXd::Zero(n_, n_);
  p_.resize(n_, n_);
  q_.resize(n_, n_);
  dq_.resize(n_, n_);
  dp_.resize(n_, n_);
  dl_.resize(n_, n_);
}

Eigen::VectorXd NeuralObjective::Initialize(std::mt19937_64& rng) const {
  Eigen::VectorXd params = mlp_.Initialize(InitScheme::kHeGlorot, rng);
  const double softplus_inverse_of_one = std::log(std::expm1(1.0));
  params.segment(mlp_.output_bias_offset(), n_).setConstant(softplus_inverse_of_one);
  return params;
}

double NeuralObjective::Evaluate(const Eigen::VectorXd& params, Eigen::VectorXd* gradient,
                                 Eigen::MatrixXd* q_scaled) {
  mlp_.Forward(params, inputs_, &workspace_);
  const Eigen::MatrixXd& raw = workspace_.activation.back();  // p x K
  const double batch = static_cast<double>(raw.cols());

  // L̄ = mean over the inputs of L(ξ̃_k): one constant factor (trap 1).
  for (std::size_t t = 0; t < order_.size(); ++t) {
    const auto [j, k] = order_[t];
    if (j == k) {
      l_(j, j) = Softplus(raw.row(t).array()).sum() / batch;
    } else {
      l_(j, k) = raw.row(t).sum() / batch;
    }
  }
  // Q̃ = a·P/tr P + δI with P = L̄L̄ᵀ, a = (1−δ)n: tr Q̃ = n, eig(Q̃) ∈ [δ, n].
  p_.noalias() = l_ * l_.transpose();
  const double trace = p_.trace();
  const double a = (1.0 - delta_) * n_;
  q_ = (a / trace) * p_;
  q_.diagonal().array() += delta_;
  if (q_scaled != nullptr) *q_scaled = q_;

  const double loss = hinge_.Evaluate(q_, gradient != nullptr ? &dq_ : nullptr);
  if (gradient == nullptr) return loss;

  // Through the normalisation: ∂ψ/∂P = a(G/t − ⟨G,P⟩/t²·I).
  const double gp = dq_.cwiseProduct(p_).sum();
  dp_ = (a / trace) * dq_;
  dp_.diagonal().array() -= a * gp / (trace * trace);
  // Through P = L̄L̄ᵀ (∂ψ/∂P symmetric): ∂ψ/∂L̄ = 2·(∂ψ/∂P)·L̄, lower part used.
  dl_.noalias() = 2.0 * dp_ * l_;

  // Through the mean and the Softplus (derivative σ(raw), evaluated at the raw output).
  Eigen::MatrixXd& d_output = workspace_.delta.back();
  for (std::size_t t = 0; t < order_.size(); ++t) {
    const auto [j, k] = order_[t];
    const double g = dl_(j, k) / batch;
    if (j == k) {
      d_output.row(t) = g * Sigmoid(raw.row(t).array()).matrix();
    } else {
      d_output.row(t).setConstant(g);
    }
  }
  gradient->resize(mlp_.parameter_count());
  mlp_.Backward(params, inputs_, &workspace_, gradient);
  return loss;
}

// ---------------------------------------------------------------- paper

PaperObjective::PaperObjective(const Eigen::MatrixXd& xi, const Eigen::MatrixXd& xi_dot,
                               double lambda, double gamma, const std::vector<int>& hidden)
    : n_(static_cast<int>(xi.cols())),
      gamma_(gamma),
      mlp_(n_, hidden, n_ * (n_ + 1) / 2),
      order_(TriangleOrder(n_)),
      inputs_(xi.transpose()) {
  if (xi.rows() != xi_dot.rows() || xi.cols() != xi_dot.cols() || xi.rows() == 0) std::abort();
  xi_ = xi.transpose().array();
  w_ = (2.0 * xi_dot + lambda * xi).transpose().array();
  const Eigen::Index samples = xi.rows();
  workspace_ = mlp_.MakeWorkspace(samples);
  l_.resize(static_cast<Eigen::Index>(order_.size()), samples);
  sigmoid_.resize(n_, samples);
  a_.resize(n_, samples);
  b_.resize(n_, samples);
  c_.resize(1, samples);
}

Eigen::VectorXd PaperObjective::Initialize(std::mt19937_64& rng) const {
  return mlp_.Initialize(InitScheme::kStandardNormal, rng);
}

double PaperObjective::Evaluate(const Eigen::VectorXd& params, Eigen::VectorXd* gradient,
                                Eigen::MatrixXd* last_q) {
  mlp_.Forward(params, inputs_, &workspace_);
  const Eigen::MatrixXd& raw = workspace_.activation.back();  // p x N
  const Eigen::Index samples = raw.cols();

  // Per-sample L_i (the reference's trap 1, reproduced on purpose).
  for (std::size_t t = 0; t < order_.size(); ++t) {
    const auto [j, k] = order_[t];
    if (j == k) {
      l_.row(t) = Softplus(raw.row(t).array());
      // The reference evaluated σ(softplus(raw)); the derivative is σ(raw).
      if (gradient != nullptr) sigmoid_.row(j) = Sigmoid(raw.row(t).array());
    } else {
      l_.row(t) = raw.row(t).array();
    }
  }
  // a = L_iᵀξ_i, b = L_iᵀw_i, c_i = a·b, all samples at once.
  a_.setZero();
  b_.setZero();
  for (std::size_t t = 0; t < order_.size(); ++t) {
    const auto [j, k] = order_[t];
    a_.row(k) += l_.row(t) * xi_.row(j);
    b_.row(k) += l_.row(t) * w_.row(j);
  }
  c_.setConstant(gamma_);
  for (int k = 0; k < n_; ++k) c_ += a_.row(k) * b_.row(k);
  const double loss = c_.max(0.0).sum() / static_cast<double>(samples);

  if (last_q != nullptr) {
    Eigen::MatrixXd l = Eigen::MatrixXd::Zero(n_, n_);
    for (std::size_t t = 0; t < order_.size(); ++t) {
      l(order_[t].first, order_[t].second) = l_(t, samples - 1);
    }
    *last_q = l * l.transpose();
  }
  if (gradient == nullptr) return loss;

  // ∂ψ/∂c_i = [c_i + γ > 0]/N; ∂c_i/∂L_jk = ξ_j b_k + w_j a_k.
  c_ = (c_ > 0.0).cast<double>() / static_cast<double>(samples);
  Eigen::MatrixXd& d_output = workspace_.delta.back();
  for (std::size_t t = 0; t < order_.size(); ++t) {
    const auto [j, k] = order_[t];
    if (j == k) {
      d_output.row(t) =
          (c_ * (xi_.row(j) * b_.row(k) + w_.row(j) * a_.row(k)) * sigmoid_.row(j)).matrix();
    } else {
      d_output.row(t) = (c_ * (xi_.row(j) * b_.row(k) + w_.row(j) * a_.row(k))).matrix();
    }
  }
  gradient->resize(mlp_.parameter_count());
  mlp_.Backward(params, inputs_, &workspace_, gradient);
  return loss;
}

}  // namespace lyapcert::internal
