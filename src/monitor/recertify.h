// Re-certification of one window, warm-started from the last certificate,
// with learning off the evaluation path.
#pragma once

#include <Eigen/Core>
#include <future>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "lyapcert/certify.h"
#include "lyapcert/dataset.h"
#include "lyapcert/monitor.h"

namespace lyapcert::monitor {

/// Judges each window with the verifier (docs/verdict.md, docs/monitor.md).
///
/// Candidates, in order: the Q the last background learning produced (new
/// since the last evaluation), the last certified Q, the last learned Q that
/// did not certify. Each is verified on the window with the input gain B it
/// was learned with, laid out for the window's input columns by name
/// (GainForInputs; an input never identified gets 0, its effect counts as
/// unexplained). The first that certifies gives the verdict; else the
/// verdict is the newest candidate's, so `not_certified` (an alert) is always
/// the verifier's evidence of non-contraction on this window, and
/// `inconclusive` is never turned into one.
///
/// Learning (Certify) never runs on the evaluation path: when no candidate
/// certifies (or every `relearn_every` evaluations), a background thread
/// learns on a copy of the window; its Q is adopted at the next evaluation
/// after it finished (`AwaitLearning` first makes a replay deterministic: as
/// if the log time between two evaluations had passed). While learning
/// keeps failing it is retried after 1, 3, 7, 7, ... evaluations.
///
/// A window that fails only because of its newest seconds (a fresh excursion
/// that has not decayed yet) is judged without them: at least
/// `guard_seconds`, at least 1/λ of the certificate tried, and only as long
/// as the window itself shows no decisive growth.
///
/// A not_certified verdict stands only once it has lasted `confirm_seconds`
/// of log time (until then the status is inconclusive and says so): a stable
/// loop pushed by an input the log does not hold shows growth for as long as
/// the push lasts, a loss of stability keeps showing it.
class Recertifier {
 public:
  Recertifier(CertifyOptions options, int relearn_every, double guard_seconds,
              double confirm_seconds = 0);
  ~Recertifier();
  Recertifier(const Recertifier&) = delete;
  Recertifier& operator=(const Recertifier&) = delete;

  /// Builds the window's dataset (MakeDataset) and judges it. Fills every
  /// field of the evaluation but t, latency_ms, window_full and
  /// malformed_rows. Throws InputError if the window is not usable.
  [[nodiscard]] MonitorEvaluation Evaluate(const RawSeries& series, const LoadOptions& load);
  /// Blocks until a background learning (if any) has finished; its result is
  /// adopted by the next Evaluate. Returns the wall time waited (ms).
  double AwaitLearning();
  /// A background learning is running.
  [[nodiscard]] bool learning() const { return job_.valid(); }

  /// The data the last verdict rests on (the guarded window if it was used).
  [[nodiscard]] const std::optional<Dataset>& dataset() const { return dataset_; }
  /// The whole last window (differs from dataset() when guarded).
  [[nodiscard]] const Dataset& window_dataset() const {
    return window_dataset_ ? *window_dataset_ : *dataset_;
  }

  /// The last evaluation as a certify result (for the certificate file).
  [[nodiscard]] const std::optional<CertifyResult>& last_result() const { return last_; }
  [[nodiscard]] const CertifyOptions& options() const { return options_; }
  /// Forgets the warm start (e.g. after the column layout changed).
  void Reset();

 private:
  struct Candidate {
    Eigen::MatrixXd q;  // physical units
    double lambda = 0;  // rate it was last stated at
    std::string what;   // for the notes
  };
  struct Learned {
    CertifyResult result;
    std::vector<double> axis_windows;  // the differentiator's, per axis
  };

  // The verified result for `q` on the data (nothing if it does not
  // certify and `certified_only`, or if q does not fit the data).
  [[nodiscard]] std::optional<CertifyResult> TryQ(const Dataset& data, const Eigen::MatrixXd& q,
                                                  double lambda_hint, bool certified_only) const;
  [[nodiscard]] double GuardSeconds(double lambda) const;
  // The known input gain laid out for the data's input columns.
  [[nodiscard]] Eigen::MatrixXd GainFor(const Dataset& data) const;
  // The gain the window is judged with: B identified on the window itself
  // for the inputs it moves, GainFor's for the others.
  [[nodiscard]] Eigen::MatrixXd WindowGain(const Dataset& data) const;
  void RememberGain(const InputModel& input);
  void StartLearning(const RawSeries& series, const LoadOptions& load);
  void AdoptLearning();

  // One evaluation's working state (docs/monitor.md, "Each evaluation").
  struct Window {
    const RawSeries* series = nullptr;
    LoadOptions fixed;  // the load options with the differentiator window kept
    double t_begin = 0, t_end = 0;
    double head_guard = -1;          // the guard `head` was built for
    std::optional<Dataset> head;     // the window without its newest seconds
    std::optional<Dataset> guarded;  // the head, when a verdict rests on it
    double judged_until = 0;
  };
  // Builds the window's dataset with the kept differentiator window.
  Window PrepareWindow(const RawSeries& series, const LoadOptions& load);
  // The window judged without its newest seconds (a fresh excursion), if
  // that certifies.
  std::optional<CertifyResult> TryGuarded(const Candidate& c, Window& w);
  // Every candidate on the window; the first that certifies wins, else the
  // newest one's verdict (`chosen` = nullptr).
  std::optional<CertifyResult> JudgeCandidates(Window& w, const Candidate** chosen);
  // Learning off the evaluation path, when nothing certifies (after the
  // back-off) or every relearn_every evaluations.
  void ScheduleLearning(bool certified, bool was_fresh, bool no_candidates, const RawSeries& series,
                        const LoadOptions& load);
  // The persistence rule: a not_certified status stands once it lasted.
  void ApplyPersistence(bool provisional, bool stands_at_once, double t_end,
                        MonitorEvaluation* evaluation);

  CertifyOptions options_;
  int relearn_every_;
  double guard_seconds_;
  double confirm_seconds_;
  std::optional<double> not_certified_since_;  // log time of the first not_certified in a row
  std::vector<double> axis_windows_;           // differentiator windows chosen when last learning
  std::optional<Candidate> fresh_;             // learned, not yet tried on a window
  std::optional<Candidate> failed_;            // last learned Q that did not certify
  std::optional<Candidate> certified_;         // last certified Q
  // Column of B per input name, from every learning (the reference may rest
  // during one window and move in the next: its gain stays known).
  std::map<std::string, Eigen::VectorXd> gain_columns_;
  Eigen::Index gain_rows_ = 0;
  mutable const Dataset* gain_cache_data_ = nullptr;  // WindowGain's last dataset
  mutable Eigen::Index gain_cache_samples_ = 0;
  mutable Eigen::MatrixXd gain_cache_;
  int backoff_ = 0;    // evaluations to skip learning after a failure
  int cold_wait_ = 0;  // of which still to go
  int since_learning_ = 0;
  Verdict last_status_ = Verdict::kNotRun;  // the previous evaluation's status
  std::future<Learned> job_;
  std::optional<CertifyResult> last_;
  std::optional<Dataset> dataset_;
  std::optional<Dataset> window_dataset_;
};

/// The rows with time ≤ `until`.
[[nodiscard]] RawSeries HeadSeries(const RawSeries& series, double until);

/// Fills the evaluation's certificate fields from a certify result.
void FillEvaluation(const CertifyResult& result, MonitorEvaluation* evaluation);

}  // namespace lyapcert::monitor
