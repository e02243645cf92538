// lyapcert — internal: the training objectives of the learners, with their
// exact gradients (checked by finite differences in tests/unit/learn_*).
#pragma once

#include <Eigen/Core>
#include <utility>
#include <vector>

#include "learn/neural/mlp.h"
#include "lyapcert/scaling.h"

namespace lyapcert::internal {

/// The neural learner's loss at a constant Q̃: the mean hinge
/// ψ = (1/N)Σ max(0, c̃_i + γ) on scaled data and, if `gradient`, ∂ψ/∂Q̃ as
/// a symmetric G with dψ = ⟨G, dQ̃⟩ (an asymmetric Q̃ is read as its
/// symmetric part). For Certify's cross-check (the learner's loss at the
/// convex optimum), the tests and the benchmarks.
double HingeLoss(const ScaledData& data, const Eigen::MatrixXd& q, double lambda_scaled,
                 double gamma, Eigen::MatrixXd* gradient = nullptr);

/// Entries of a lower-triangular n x n matrix in network-output order: the
/// n diagonal entries first (Softplus outputs), then the strictly lower ones
/// column by column. p = n(n+1)/2 entries.
std::vector<std::pair<int, int>> TriangleOrder(int n);

/// c_i(Q) = 2ξ_iᵀQξ̇_i + λξ_iᵀQξ_i = ξ_iᵀQw_i with w_i = 2ξ̇_i + λξ_i is
/// linear in Q: c = F·v(Q), v(Q) the entries of TriangleOrder. Column t of F
/// is ξ_j∘w_j for a diagonal entry (j, j) and ξ_j∘w_k + ξ_k∘w_j for (j, k).
class HingeObjective {
 public:
  HingeObjective(const Eigen::MatrixXd& xi, const Eigen::MatrixXd& xi_dot, double lambda,
                 double gamma);

  int dimension() const { return n_; }
  Eigen::Index samples() const { return features_.rows(); }

  /// ψ(Q) = (1/N)Σ max(0, c_i + γ). If `gradient`, ∂ψ/∂Q as a symmetric
  /// matrix G with dψ = ⟨G, dQ⟩ for every symmetric dQ, i.e. G = (1/N)Σ_active
  /// sym(ξ_i w_iᵀ), computed as F ᵀ·mask (no per-sample loop).
  double Evaluate(const Eigen::MatrixXd& q, Eigen::MatrixXd* gradient);

 private:
  int n_ = 0;
  double gamma_ = 0;
  std::vector<std::pair<int, int>> order_;
  Eigen::MatrixXd features_;  // N x p, column-major: each column one sweep over N
  Eigen::VectorXd v_, c_, mask_, dv_;
};

/// The neural learner's loss as a function of the network parameters:
///   L̄ = mean_k L(ξ̃_k) over the network inputs (Softplus diagonal),
///   Q̃ = (1−δ)·n·L̄L̄ᵀ/tr(L̄L̄ᵀ) + δI,  δ = n/max_condition,
///   ψ = (1/N)Σ_i max(0, c̃_i(Q̃) + γ) over every sample.
class NeuralObjective {
 public:
  /// network_inputs: K x n samples fed through the network; xi, xi_dot: the
  /// N x n samples of the loss (scaled coordinates).
  NeuralObjective(const Eigen::MatrixXd& network_inputs, const Eigen::MatrixXd& xi,
                  const Eigen::MatrixXd& xi_dot, double lambda, double gamma,
                  const std::vector<int>& hidden, double max_condition);

  const Mlp& mlp() const { return mlp_; }
  /// He/Glorot weights, zero biases except the diagonal outputs' bias
  /// Softplus⁻¹(1), so the first L̄ is near the identity.
  Eigen::VectorXd Initialize(std::mt19937_64& rng) const;

  /// ψ at `params`; optional ∂ψ/∂params (resized) and the constant Q̃.
  double Evaluate(const Eigen::VectorXd& params, Eigen::VectorXd* gradient,
                  Eigen::MatrixXd* q_scaled);

 private:
  int n_ = 0;
  double delta_ = 0;
  Mlp mlp_;
  Eigen::MatrixXd inputs_;  // n x K
  HingeObjective hinge_;
  std::vector<std::pair<int, int>> order_;
  Mlp::Workspace workspace_;
  Eigen::MatrixXd sigmoid_;  // n x K: Softplus' of the diagonal outputs
  Eigen::MatrixXd l_, p_, q_, dq_, dp_, dl_;
};

/// The reference method's loss (DESIGN.md): per-sample Q_i = L(ξ_i)L(ξ_i)ᵀ,
///   ψ = (1/N)Σ_i max(0, 2ξ_iᵀQ_iξ̇_i + λξ_iᵀQ_iξ_i + γ),
/// on the data as given (no scaling). Vectorised over samples: per sample
/// a = L_iᵀξ_i, b = L_iᵀw_i, c_i = a·b, ∂c_i/∂L_i = ξ_i bᵀ + w_i aᵀ.
class PaperObjective {
 public:
  PaperObjective(const Eigen::MatrixXd& xi, const Eigen::MatrixXd& xi_dot, double lambda,
                 double gamma, const std::vector<int>& hidden);

  const Mlp& mlp() const { return mlp_; }
  /// Every weight N(0, 1), biases zero (the reference's initialisation).
  Eigen::VectorXd Initialize(std::mt19937_64& rng) const;

  /// ψ at `params`; optional gradient and the last sample's Q_{N−1}.
  double Evaluate(const Eigen::VectorXd& params, Eigen::VectorXd* gradient,
                  Eigen::MatrixXd* last_q);

 private:
  using RowArray = Eigen::Array<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  int n_ = 0;
  double gamma_ = 0;
  Mlp mlp_;
  std::vector<std::pair<int, int>> order_;
  Eigen::MatrixXd inputs_;  // n x N, network input
  RowArray xi_, w_;         // n x N, each row contiguous over samples
  Mlp::Workspace workspace_;
  RowArray l_, sigmoid_, a_, b_;  // p x N, n x N, n x N, n x N
  Eigen::ArrayXXd c_;             // 1 x N
};

}  // namespace lyapcert::internal
