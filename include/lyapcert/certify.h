// lyapcert — the main entry point: learn a Q, verify it, give a verdict.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "lyapcert/convex.h"
#include "lyapcert/dataset.h"
#include "lyapcert/learn.h"
#include "lyapcert/verdict.h"
#include "lyapcert/verify.h"

namespace lyapcert {

enum class Method { kNeural, kPaper, kConvex };
[[nodiscard]] std::string_view to_string(Method method);
/// Inverse of to_string ("neural", "paper", "convex"); throws InputError.
[[nodiscard]] Method MethodFromString(std::string_view name);

struct CertifyOptions {
  Method method = Method::kNeural;
  /// Decay rate λ in 1/(time unit). Unset: the verdict does not depend on a
  /// guess; λ is chosen from the data (docs/verdict.md) and λ_max reported.
  std::optional<double> lambda;
  NeuralOptions neural;
  PaperOptions paper;
  ConvexOptions convex;
  VerifyOptions verify;
  std::uint64_t seed = 1;
  int threads = 0;  ///< 0 = all cores
  ProgressFn progress;

  /// Throws InputError naming the offending field and value.
  void Validate() const;
};

struct CertifyTimings {
  double learn_seconds = 0;
  double verify_seconds = 0;
  double total_seconds = 0;
  int threads = 1;
};

struct CertifyResult {
  Verdict verdict = Verdict::kNotRun;
  Method method = Method::kNeural;
  double lambda = 0;           ///< rate the certificate is stated at
  Eigen::MatrixXd q;           ///< physical units
  Eigen::MatrixXd l;           ///< Cholesky factor of q (lower)
  Verification verification;
  LearnResult learning;        ///< runs of the learner (empty for convex)
  int best_run = -1;
  ScaledData scaling;          ///< coordinates used for learning (xi arrays cleared)
  CertifyTimings timings;
  std::vector<std::string> notes;  ///< caveats worth showing the user

  /// A few lines: verdict, V, λ, ε, bounds, violations, confidence.
  [[nodiscard]] std::string BriefReport() const;
  /// Everything, including per-axis evidence and the worst violations.
  [[nodiscard]] std::string FullReport() const;
};

/// Learns and verifies a certificate on the data. Throws InputError on bad
/// options or data too small to learn from.
[[nodiscard]] CertifyResult Certify(const Dataset& data, const CertifyOptions& options = {});

/// "V = 1.2 e² + 0.3 e·ė + ..." with the axis names, physical units.
[[nodiscard]] std::string FormatQuadratic(const Eigen::MatrixXd& q, const std::vector<std::string>& axes);

}  // namespace lyapcert
