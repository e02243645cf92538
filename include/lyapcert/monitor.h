// lyapcert — live monitoring: re-certify a running system on a sliding window
// of its log, alert when it can no longer be certified (docs/monitor.md).
#pragma once

#include <Eigen/Core>
#include <atomic>
#include <cstddef>
#include <functional>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "lyapcert/certify.h"
#include "lyapcert/dataset.h"
#include "lyapcert/verdict.h"

namespace lyapcert {

/// One re-certification of the window, as printed on stdout (one JSON line).
struct MonitorEvaluation {
  double t = 0;  ///< log time of the newest sample in the window
  Verdict status = Verdict::kNotRun;
  double lambda = 0;                   ///< rate the certificate is stated at, 1/(time unit)
  double lambda_max = 0;               ///< best rate the current Q certifies (0 if none)
  double epsilon = 0;                  ///< ε = λ·level (physical units of V per time unit)
  double level = 0;                    ///< claimed set {V ≤ level}
  std::vector<double> ultimate_bound;  ///< per axis, user's units: sqrt(level·(Q⁻¹)_kk)
  double violation_rate = 0;           ///< violations / samples outside the claimed set
  double latency_ms = 0;               ///< wall time of this evaluation (dataset + learn + verify)
  Eigen::Index samples = 0;            ///< samples in the window
  double window_span = 0;              ///< t_newest − t_oldest of the window
  /// The verdict covers the window up to this time: t, or earlier when the
  /// newest seconds hold a fresh excursion that cannot show its decay yet
  /// (docs/monitor.md, "trailing guard").
  double judged_until = 0;
  bool window_full = false;  ///< the stream has lasted at least `window` seconds
  bool warm = false;         ///< the previous certificate was reused (no re-learning)
  /// A background learning runs after this evaluation (its Q is tried at the
  /// next one); learning is never on the evaluation path.
  bool learning = false;
  /// This evaluation raised an alert (a full window turned not_certified
  /// after a certified one, or at the start).
  bool alert = false;
  std::size_t malformed_rows = 0;  ///< malformed lines skipped so far
  std::string reason;              ///< one sentence from the verifier (or why none ran)
  Eigen::MatrixXd q;               ///< the Q verified, physical units (empty if none)
};

/// The default window (MonitorOptions::window unset) for a stream whose
/// median sample interval is `median_interval`: max(30, 100 · interval).
[[nodiscard]] double MonitorWindowSeconds(double median_interval);

/// The evaluation as one JSON object on one line (no newline): "t",
/// "status", "lambda_max", "epsilon", "ultimate_bound", "violation_rate",
/// "latency_ms" and the other fields of MonitorEvaluation but `q`.
[[nodiscard]] std::string MonitorEvaluationJson(const MonitorEvaluation& evaluation,
                                                const std::vector<std::string>& axes);

struct MonitorOptions {
  /// A CSV file still being written (followed like `tail -f`; truncation or
  /// rotation restarts the stream), or "-" for standard input. Ignored when
  /// `listen` is set.
  std::string source;
  /// "HOST:PORT" (or "PORT", loopback): accept rows over TCP instead. One
  /// client at a time, header first on every connection; a new connection
  /// replaces the current one.
  std::string listen;
  /// Columns, as for certify (empty: `<axis>_ref`,`<axis>` pairs or
  /// `<axis>_err` columns are detected from the header).
  ColumnSpec columns;
  /// Delimiter ('\0' sniffs comma, semicolon or tab from the header),
  /// differentiator window, gap factor and min_samples are used; from/to and
  /// skip_bad_rows are not (malformed lines are always skipped and counted).
  LoadOptions load;
  /// Length of the window in log time units (seconds by convention). Unset:
  /// the longer of 30 s and 100 sample intervals (the median of the stream's
  /// first 10), so a slowly sampled loop's window holds enough samples to
  /// show a capture's decay (MonitorWindowSeconds).
  std::optional<double> window;
  /// Log time between two evaluations.
  double every = 2;
  /// Log time a not_certified verdict must last before it stands (and
  /// alerts); until then the status is inconclusive and says so. A stable
  /// loop pushed by an input the log does not hold (a setpoint move beside
  /// precomputed errors) shows growth while the push lasts; a loss of
  /// stability keeps showing it. 0: every not_certified verdict stands.
  double confirm = 4;
  /// Unset: live — rows are handled as they arrive; when the reader is
  /// behind (a backlog is buffered), due evaluations are merged into one on
  /// the newest data. Set: replay a finished log (a file is read to its end,
  /// not followed) at `replay` × real time; +infinity = as fast as possible.
  /// Every due evaluation is made.
  std::optional<double> replay;
  /// Most samples the ring buffer holds; the oldest are dropped beyond it
  /// (bounded memory whatever the rate).
  std::size_t max_window_samples = 100000;
  /// Shell command (/bin/sh -c) run, without waiting, on each alert: a
  /// full window whose status is not_certified, after a certified one (or
  /// at the start). Re-armed by the next certified window. Its environment
  /// has LYAPCERT_T, LYAPCERT_STATUS, LYAPCERT_PREVIOUS_STATUS,
  /// LYAPCERT_LAMBDA_MAX, LYAPCERT_REASON, LYAPCERT_SOURCE and LYAPCERT_JSON
  /// (the evaluation line); its stdout goes to our stderr so the JSON stream
  /// stays clean.
  std::string on_alert;
  /// "HOST:PORT" (or "PORT", loopback; port 0 picks a free one): serve the
  /// live dashboard there. The bound address is announced on `human_err`.
  std::string serve;
  /// Write the last evaluated certificate here (atomically) when the monitor
  /// stops, also on a stop request.
  std::string json_path;
  /// Learning options for windows the previous certificate no longer covers.
  CertifyOptions certify;
  /// Re-learn on a warm-verified window at least every this many
  /// evaluations (0: never), so λ_max can rise again after a poor stretch.
  int relearn_every = 0;
  /// > 0: stop (MonitorEnd::kIdleTimeout) when no row has arrived for this
  /// many wall seconds. 0: wait for the source's end or `stop`.
  double idle_timeout = 0;
  /// Polled between reads (at least every 0.1 s): true means stop now
  /// (MonitorEnd::kStopRequested). The caller sets it, from a signal handler
  /// or another thread; the monitor never installs handlers itself.
  const std::atomic<bool>* stop = nullptr;
  /// Called after each evaluation (tests and embedding), from the calling thread.
  std::function<void(const MonitorEvaluation&)> on_evaluation;

  /// Throws InputError naming the offending field and value.
  void Validate() const;
};

/// Why a monitoring run ended.
enum class MonitorEnd {
  kSourceEnded,    ///< end of file (replay), of standard input
  kIdleTimeout,    ///< no row for `idle_timeout` seconds
  kStopRequested,  ///< `stop` was set
};

/// What a monitoring run did.
struct MonitorSummary {
  MonitorEnd end = MonitorEnd::kSourceEnded;
  /// Why the last certificate could not be written to `json_path` (empty:
  /// written, or nothing to write).
  std::string output_error;
  std::size_t rows = 0;            ///< data rows accepted
  std::size_t malformed_rows = 0;  ///< lines skipped
  std::size_t restarts = 0;        ///< truncations, rotations, new connections
  std::size_t layout_changes = 0;  ///< restarts with other columns: each began a new run
  std::size_t evaluations = 0;
  std::size_t alerts = 0;                ///< transitions to not_certified
  std::size_t dropped_for_capacity = 0;  ///< rows evicted by max_window_samples
  std::vector<double> latencies_ms;      ///< one per evaluation
  std::optional<MonitorEvaluation> last;
};

/// Runs the monitor until the source ends, `idle_timeout` passes or `stop`
/// is set (MonitorSummary::end says which). Prints one JSON line per evaluation on `json_out` and
/// short human lines (evaluations, malformed lines, restarts) on `human_err`. Throws InputError on
/// bad options, an unreadable source, a header that does not hold the columns, or an address that
/// cannot be bound.
MonitorSummary RunMonitor(const MonitorOptions& options, std::ostream& json_out,
                          std::ostream& human_err);

}  // namespace lyapcert
