// lyapcert — the learners: the neural default and the reference method.
#include "lyapcert/learn.h"

#include <Eigen/Core>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <limits>
#include <mutex>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <thread>

#include "learn/neural/mlp.h"
#include "learn/neural/objectives.h"
#include "lyapcert/error.h"
#include "support/option_check.h"

namespace lyapcert {
namespace {

class ScopedEigenThreads {
 public:
  explicit ScopedEigenThreads(int threads) : previous_(Eigen::nbThreads()) {
    Eigen::setNbThreads(threads);
  }
  ~ScopedEigenThreads() { Eigen::setNbThreads(previous_); }
  ScopedEigenThreads(const ScopedEigenThreads&) = delete;
  ScopedEigenThreads& operator=(const ScopedEigenThreads&) = delete;

 private:
  int previous_;
};

template <typename T>
std::string Str(T value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

using internal::RequireOption;

void ValidateHidden(const std::vector<int>& hidden, const std::string& prefix) {
  for (std::size_t l = 0; l < hidden.size(); ++l) {
    RequireOption(hidden[l] >= 1, prefix + ".hidden[" + Str(l) + "]", ">= 1 (a layer width)",
                  hidden[l]);
  }
}

void ValidateSamples(const Eigen::MatrixXd& xi, const Eigen::MatrixXd& xi_dot,
                     const std::string& what) {
  if (xi.rows() == 0 || xi.cols() == 0) {
    throw InputError(what + ": no samples to learn from (" + Str(xi.rows()) + " x " +
                     Str(xi.cols()) + ")");
  }
  if (xi_dot.rows() != xi.rows() || xi_dot.cols() != xi.cols()) {
    throw InputError(what + ": xi is " + Str(xi.rows()) + " x " + Str(xi.cols()) +
                     " but xi_dot is " + Str(xi_dot.rows()) + " x " + Str(xi_dot.cols()));
  }
  if (!xi.allFinite() || !xi_dot.allFinite()) {
    throw InputError(what + ": xi or xi_dot holds NaN or Inf");
  }
}

void ValidateScaled(const ScaledData& data) {
  ValidateSamples(data.xi, data.xi_dot, "scaled data");
  if (data.scale.size() != data.xi.cols()) {
    throw InputError("scaled data: scale has " + Str(data.scale.size()) +
                     " entries, n = " + Str(data.xi.cols()));
  }
}

void ValidateNeural(const NeuralOptions& o, int n, double lambda_scaled, int threads) {
  ValidateHidden(o.hidden, "neural");
  RequireOption(o.epochs >= 1, "neural.epochs", ">= 1", o.epochs);
  RequireOption(std::isfinite(o.learning_rate) && o.learning_rate > 0, "neural.learning_rate",
                "finite and > 0", o.learning_rate);
  RequireOption(std::isfinite(o.gamma) && o.gamma >= 0, "neural.gamma", "finite and >= 0", o.gamma);
  RequireOption(o.restarts >= 1, "neural.restarts", ">= 1", o.restarts);
  RequireOption(o.network_samples >= 1, "neural.network_samples", ">= 1", o.network_samples);
  RequireOption(o.loss_samples >= 1, "neural.loss_samples", ">= 1", o.loss_samples);
  internal::RequireMaxCondition("neural.max_condition", o.max_condition, n, false);
  RequireOption(std::isfinite(lambda_scaled) && lambda_scaled >= 0, "lambda (scaled)",
                "finite and >= 0", lambda_scaled);
  RequireOption(threads >= 0, "threads", ">= 0 (0: all cores)", threads);
}

void ValidatePaper(const PaperOptions& o) {
  ValidateHidden(o.hidden, "paper");
  RequireOption(o.epochs >= 1, "paper.epochs", ">= 1", o.epochs);
  RequireOption(std::isfinite(o.learning_rate) && o.learning_rate > 0, "paper.learning_rate",
                "finite and > 0", o.learning_rate);
  RequireOption(std::isfinite(o.gamma) && o.gamma >= 0, "paper.gamma", "finite and >= 0", o.gamma);
  RequireOption(std::isfinite(o.lambda) && o.lambda >= 0, "paper.lambda", "finite and >= 0",
                o.lambda);
  RequireOption(o.max_restarts >= 1, "paper.max_restarts", ">= 1", o.max_restarts);
}

// Rows of an even stride: at most `count` samples, the same every run.
Eigen::MatrixXd StrideRows(const Eigen::MatrixXd& x, int count) {
  const Eigen::Index samples = x.rows();
  const Eigen::Index k = std::min<Eigen::Index>(samples, count);
  Eigen::MatrixXd rows(k, x.cols());
  for (Eigen::Index r = 0; r < k; ++r) rows.row(r) = x.row(r * samples / k);
  return rows;
}

}  // namespace

ScaledData LossSamples(const ScaledData& data, int count) {
  if (data.xi.rows() <= count) return data;
  ScaledData out;
  out.xi = StrideRows(data.xi, count);
  out.xi_dot = StrideRows(data.xi_dot, count);
  out.scale = data.scale;
  out.rate_scale = data.rate_scale;
  return out;
}

namespace {

struct Adam {
  static constexpr double kBeta1 = 0.9;
  static constexpr double kBeta2 = 0.999;
  static constexpr double kEpsilon = 1e-8;
  Eigen::ArrayXd m, v;
  double beta1_power = 1, beta2_power = 1;

  explicit Adam(Eigen::Index size) : m(Eigen::ArrayXd::Zero(size)), v(Eigen::ArrayXd::Zero(size)) {}

  void Step(double rate, const Eigen::VectorXd& gradient, Eigen::VectorXd* params) {
    beta1_power *= kBeta1;
    beta2_power *= kBeta2;
    m = kBeta1 * m + (1 - kBeta1) * gradient.array();
    v = kBeta2 * v + (1 - kBeta2) * gradient.array().square();
    const double corrected_rate = rate * std::sqrt(1 - beta2_power) / (1 - beta1_power);
    params->array() -= corrected_rate * m / (v.sqrt() + kEpsilon * std::sqrt(1 - beta2_power));
  }
};

// One restart of the neural learner. Touches nothing shared but its counter.
TrainingRun TrainNeural(const ScaledData& data, const Eigen::MatrixXd& network_inputs,
                        double lambda_scaled, const NeuralOptions& options, std::uint64_t run_seed,
                        std::atomic<long>* epochs_done) {
  internal::NeuralObjective objective(network_inputs, data.xi, data.xi_dot, lambda_scaled,
                                      options.gamma, options.hidden, options.max_condition);
  std::mt19937_64 rng(run_seed);
  Eigen::VectorXd params = objective.Initialize(rng);
  Eigen::VectorXd gradient(params.size());
  Adam adam(params.size());
  Eigen::MatrixXd q, best_q;
  double best_loss = std::numeric_limits<double>::infinity();

  TrainingRun run;
  run.seed = run_seed;
  run.loss.reserve(static_cast<std::size_t>(options.epochs) + 1);
  // loss[e] is the loss after e updates; the last evaluation has no update.
  for (int e = 0; e <= options.epochs; ++e) {
    const bool update = e < options.epochs;
    const double loss = objective.Evaluate(params, update ? &gradient : nullptr, &q);
    run.loss.push_back(loss);
    if (!std::isfinite(loss) || !q.allFinite() || (update && !gradient.allFinite())) {
      run.diverged = true;
      break;
    }
    if (loss < best_loss) {
      best_loss = loss;
      best_q = q;
    }
    if (!update) break;
    if (options.optimizer == Optimizer::kAdam) {
      adam.Step(options.learning_rate, gradient, &params);
    } else {
      params -= options.learning_rate * gradient;
    }
    epochs_done->fetch_add(1, std::memory_order_relaxed);
  }
  run.accepted = !run.diverged && best_q.size() > 0;
  run.q_scaled = run.accepted ? best_q
                              : Eigen::MatrixXd::Constant(data.xi.cols(), data.xi.cols(),
                                                          std::numeric_limits<double>::quiet_NaN());
  run.q_physical = ToPhysical(data, run.q_scaled);
  return run;
}

bool PaperAccepts(const std::vector<double>& loss, int epochs) {
  if (static_cast<int>(loss.size()) != epochs) return false;
  const double first = loss.front();
  const double last = loss.back();
  if (!(last <= 0.01 * first && last <= 1.0)) return false;
  // Non-increasing at 10 evenly spaced epochs, the first and the last included.
  constexpr int kCheckpoints = 10;
  double previous = std::numeric_limits<double>::infinity();
  for (int k = 0; k < kCheckpoints; ++k) {
    const auto index = static_cast<std::size_t>(
        std::lround(static_cast<double>(k) * (epochs - 1) / (kCheckpoints - 1)));
    if (loss[index] > previous) return false;
    previous = loss[index];
  }
  return true;
}

}  // namespace

LearnResult LearnNeural(const ScaledData& data, double lambda_scaled, const NeuralOptions& options,
                        std::uint64_t seed, int threads, const ProgressFn& progress) {
  ValidateScaled(data);
  ValidateNeural(options, static_cast<int>(data.xi.cols()), lambda_scaled, threads);

  std::optional<ScaledData> strided;
  if (data.xi.rows() > options.loss_samples) strided = LossSamples(data, options.loss_samples);
  const ScaledData& train = strided ? *strided : data;
  const Eigen::MatrixXd network_inputs = StrideRows(train.xi, options.network_samples);
  LearnResult result;
  result.loss_samples = train.xi.rows();
  result.runs.resize(static_cast<std::size_t>(options.restarts));
  std::atomic<int> next_run{0};
  std::atomic<long> epochs_done{0};
  std::mutex mutex;
  std::condition_variable finished_cv;
  int finished = 0;

  // Runs are independent and collected by index: the result does not depend
  // on the number of threads or on the order they finish in.
  auto worker = [&] {
    for (int r; (r = next_run.fetch_add(1)) < options.restarts;) {
      result.runs[static_cast<std::size_t>(r)] =
          TrainNeural(train, network_inputs, lambda_scaled, options,
                      internal::SubSeed(seed, static_cast<std::uint64_t>(r)), &epochs_done);
      {
        std::lock_guard<std::mutex> lock(mutex);
        ++finished;
      }
      finished_cv.notify_one();
    }
  };

  // Parallelism is across restarts, not inside them. Eigen's thread count is
  // process-wide: set for this call and restored after.
  const ScopedEigenThreads single_threaded_eigen(1);
  int pool = threads == 0 ? static_cast<int>(std::thread::hardware_concurrency()) : threads;
  pool = std::clamp(pool, 1, options.restarts);
  if (pool == 1 && !progress) {
    worker();
  } else {
    std::vector<std::thread> workers;
    for (int t = 0; t < pool; ++t) workers.emplace_back(worker);
    // The calling thread only waits and reports progress.
    const double total = static_cast<double>(options.restarts) * options.epochs;
    std::unique_lock<std::mutex> lock(mutex);
    while (finished < options.restarts) {
      finished_cv.wait_for(lock, std::chrono::milliseconds(20));
      if (progress) {
        const double done = static_cast<double>(epochs_done.load(std::memory_order_relaxed));
        lock.unlock();
        progress(std::min(1.0, done / total));
        lock.lock();
      }
    }
    lock.unlock();
    for (std::thread& t : workers) t.join();
  }
  if (progress) progress(1.0);
  return result;
}

LearnResult LearnPaper(const Dataset& data, const PaperOptions& options, std::uint64_t seed,
                       const ProgressFn& progress) {
  ValidateSamples(data.xi, data.xi_dot, data.source.empty() ? "data" : data.source);
  ValidatePaper(options);
  const Eigen::Index n = data.xi.cols();
  internal::PaperObjective objective(data.xi, data.xi_dot, options.lambda, options.gamma,
                                     options.hidden);
  LearnResult result;
  result.loss_samples = data.xi.rows();
  Eigen::VectorXd gradient(objective.mlp().parameter_count());
  for (int r = 0; r < options.max_restarts; ++r) {
    TrainingRun run;
    run.seed = internal::SubSeed(seed, static_cast<std::uint64_t>(r));
    std::mt19937_64 rng(run.seed);
    Eigen::VectorXd params = objective.Initialize(rng);
    Eigen::MatrixXd last_q =
        Eigen::MatrixXd::Constant(n, n, std::numeric_limits<double>::quiet_NaN());
    run.loss.reserve(static_cast<std::size_t>(options.epochs));
    for (int e = 0; e < options.epochs; ++e) {
      const bool last_epoch = e + 1 == options.epochs;
      const double loss = objective.Evaluate(params, &gradient, last_epoch ? &last_q : nullptr);
      run.loss.push_back(loss);
      if (!std::isfinite(loss) || !gradient.allFinite()) {
        run.diverged = true;  // raw flight units overflow the reference's net
        break;
      }
      params -= options.learning_rate * gradient;  // the reference: plain full-batch GD
      if (progress) progress((r + (e + 1.0) / options.epochs) / options.max_restarts);
    }
    if (!last_q.allFinite()) run.diverged = true;
    run.accepted = !run.diverged && PaperAccepts(run.loss, options.epochs);
    run.q_scaled = last_q;  // physical: the paper method learns on raw data
    run.q_physical = last_q;
    const bool accepted = run.accepted;
    result.runs.push_back(std::move(run));
    if (accepted) break;
  }
  if (progress) progress(1.0);
  return result;
}

double internal::HingeLoss(const ScaledData& data, const Eigen::MatrixXd& q, double lambda_scaled,
                           double gamma, Eigen::MatrixXd* gradient) {
  ValidateSamples(data.xi, data.xi_dot, "HingeLoss");
  const Eigen::Index n = data.xi.cols();
  if (q.rows() != n || q.cols() != n) {
    throw InputError("HingeLoss: Q is " + Str(q.rows()) + " x " + Str(q.cols()) +
                     ", the data has n = " + Str(n));
  }
  RequireOption(std::isfinite(lambda_scaled), "HingeLoss lambda", "finite", lambda_scaled);
  RequireOption(std::isfinite(gamma), "HingeLoss gamma", "finite", gamma);
  // The objective reads the lower triangle; symmetrise so an asymmetric Q
  // means its symmetric part, as it does in ξᵀQξ.
  const Eigen::MatrixXd symmetric = 0.5 * (q + q.transpose());
  if (gradient != nullptr) {
    internal::HingeObjective objective(data.xi, data.xi_dot, lambda_scaled, gamma);
    return objective.Evaluate(symmetric, gradient);
  }
  // The value alone: c_i = ξ_iᵀQ(2ξ̇_i + λξ_i) column by column, without the
  // N x n(n+1)/2 feature matrix the gradient needs.
  const Eigen::MatrixXd xq = data.xi * symmetric;
  Eigen::ArrayXd c = Eigen::ArrayXd::Constant(data.xi.rows(), gamma);
  for (Eigen::Index j = 0; j < n; ++j) {
    c += xq.col(j).array() *
         (2.0 * data.xi_dot.col(j).array() + lambda_scaled * data.xi.col(j).array());
  }
  return c.max(0.0).sum() / static_cast<double>(c.size());
}

}  // namespace lyapcert
