// lyapcert — logged data: tracking errors and their derivatives, ready to
// certify. Ingestion from CSV lives here too.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace lyapcert {

/// A maximal run of samples [begin, end) without a gap; no derivative is
/// estimated across two segments.
struct Segment {
  Eigen::Index begin = 0;
  Eigen::Index end = 0;
};

/// Samples of ξ = [e; ė] and ξ̇ = [ė; ë] for m axes (n = 2m), in the user's
/// physical units, with the time stamps in the log's time unit (seconds by
/// convention; every rate is reported in 1/(time unit)).
/// Column layout of `xi`: e_1..e_m, ė_1..ė_m; of `xi_dot`: ė_1..ė_m, ë_1..ë_m.
struct Dataset {
  std::string source;             ///< file name (or a label) for messages
  std::vector<std::string> axes;  ///< one name per axis (m)
  Eigen::VectorXd time;           ///< N strictly increasing time stamps
  Eigen::MatrixXd xi;             ///< N x n
  Eigen::MatrixXd xi_dot;         ///< N x n
  Eigen::MatrixXd reference;      ///< N x m in positions mode, else 0 x 0
  Eigen::MatrixXd state;          ///< N x m in positions mode, else 0 x 0
  /// The measured input w (N x p): the reference's rate and acceleration per
  /// axis when a moving reference is given (ṙ_1..ṙ_m, r̈_1..r̈_m), then any
  /// exogenous input columns. 0 columns: no input (a constant reference).
  Eigen::MatrixXd input;
  std::vector<std::string> input_names;  ///< p names ("x.rate", "x.accel", column names)
  /// Per axis: standard deviation of the error about its local polynomial
  /// fit, an estimate of the measurement noise floor (same unit as e).
  Eigen::VectorXd noise_std;
  std::vector<Segment> segments;
  /// Differentiator window actually used per axis (time unit): each axis's
  /// own (docs/data.md), one for all with smooth_seconds, given ė and ë, or
  /// given inputs from errors.
  std::vector<double> axis_windows;
  /// The widest of axis_windows: samples closer than it share noise.
  double smoothing_window = 0;
  /// Window of the reference's own fit (positions mode, when ṙ/r̈ are estimated).
  double reference_window = 0;
  /// Reference (or error) jumps found; no derivative fit straddles one.
  std::size_t jumps = 0;
  /// Kinks of the reference found (positions mode: samples where its rate
  /// jumps, as at a filtered step's start); no derivative fit straddles one.
  std::size_t kinks = 0;
  /// The first sample of each jump kept (sorted): e jumps there with the
  /// reference, so no growth is measured across one (docs/verdict.md).
  std::vector<Eigen::Index> jump_starts;
  std::string input_sha256;             ///< hex SHA-256 of the input bytes (empty if in memory)
  std::size_t rows_read = 0;            ///< data rows read from the file
  std::size_t rows_skipped = 0;         ///< rows dropped by skip_bad_rows
  std::size_t rows_outside_window = 0;  ///< rows dropped by from/to
  /// Samples dropped because they lie in a segment (between time gaps) too
  /// short for a local fit: fewer than 2·degree + 2 = 8 samples.
  std::size_t samples_dropped_short_segments = 0;
  /// Samples dropped because they lie between a segment's start or end and a
  /// jump less than one smoothing window (or one fit) from it: their
  /// derivative fit would be one-sided over too few samples.
  std::size_t samples_dropped_at_jumps = 0;
  /// ULog input: state samples before the first sample of a series held
  /// onto them (reference, input), dropped (docs/data.md).
  std::size_t samples_before_reference = 0;

  Eigen::Index samples() const { return time.size(); }
  int axis_count() const { return static_cast<int>(axes.size()); }
  int dimension() const { return 2 * axis_count(); }
};

/// Which columns of a CSV file to read. Either `reference` + `state`
/// (e = reference − state; a reference entry may be a number, a constant
/// setpoint) or `error` (with optional `error_rate`, `error_accel`).
/// Empty `time` means auto-detect (time, t, timestamp, "Time (s)", ...).
struct ColumnSpec {
  std::string time;
  std::vector<std::string> reference;
  std::vector<std::string> state;
  std::vector<std::string> error;
  std::vector<std::string> error_rate;
  std::vector<std::string> error_accel;
  /// The reference's rate and acceleration, when logged (override estimates).
  std::vector<std::string> reference_rate;
  std::vector<std::string> reference_accel;
  /// Measured exogenous inputs (any number of columns), with a reference or
  /// with errors: the reference's motion beside precomputed errors, a wind
  /// estimate, a feed-forward term.
  std::vector<std::string> input;
};

/// How derivatives are estimated and which rows are kept.
struct LoadOptions {
  /// Field separator; '\0' sniffs it from the header (comma, semicolon, tab).
  char delimiter = '\0';
  /// Local-polynomial (Savitzky–Golay) window in time units; unset means
  /// derived from the data (see docs/data.md).
  std::optional<double> smooth_seconds;
  /// Per axis (one value per axis, else ignored; smooth_seconds wins): keep
  /// the windows an earlier dataset chose (Dataset::axis_windows) instead of
  /// choosing again. The monitor sets it between learnings; not recorded in
  /// certificates.
  std::vector<double> axis_smooth_seconds;
  /// Keep rows with t in [from, to].
  std::optional<double> from;
  std::optional<double> to;
  /// Drop (and count) rows with non-numeric, NaN or Inf cells instead of failing.
  bool skip_bad_rows = false;
  /// Accept rows with more fields than the header (the extra ones ignored).
  /// Off: such a row is an error naming its line — in a comma-delimited file
  /// it is how a decimal comma (99,9856) shows, which would read as 99.
  bool allow_extra_fields = false;
  /// A time step larger than gap_factor x the median step splits the log.
  double gap_factor = 5.0;
  /// Fewest samples a dataset may hold after loading.
  Eigen::Index min_samples = 8;
  /// The measurement's resolution (quantisation step) per axis, in the
  /// state's unit (the error's without a reference), when known — ADS-B
  /// altitude comes in 25 ft steps. One value applies to every axis; empty
  /// or 0: detected from the log, which needs a few changes on the grid, or
  /// takes as the step the lone change of a level held without noise
  /// (docs/data.md).
  /// The noise floor is never below q/√12.
  std::vector<double> resolution;
  /// Seconds a CSV read may wait for the next byte — a FIFO or pipe whose
  /// writer is silent — before it is an error naming the file; unset: wait
  /// (a regular file never waits).
  std::optional<double> read_timeout;
  /// Keep the reference and state columns in Dataset::reference / state
  /// (positions mode), which only the report's figures read. False frees
  /// them once differentiated: 2m doubles per sample less (a 10⁷-row log,
  /// docs/performance.md "Memory at scale"); the rest is the same.
  bool keep_positions = true;
};

/// Reads a CSV log, streaming (memory follows the columns used), and
/// estimates missing derivatives. Throws InputError on bad input.
[[nodiscard]] Dataset LoadCsv(const std::string& path, const ColumnSpec& columns,
                              const LoadOptions& options = {});

/// Reads a log of either kind: a PX4 ULog file (IsUlogFile in ulog.h;
/// series named topic.field, each state sample paired with the latest
/// sample at or before it of every other series, docs/data.md) or else a
/// CSV file (LoadCsv). The same validation, segmentation and differentiation
/// follow. Throws InputError on bad input.
[[nodiscard]] Dataset LoadLog(const std::string& path, const ColumnSpec& columns,
                              const LoadOptions& options = {});

/// Raw (undifferentiated) series in memory: time and either positions
/// (reference, state; N x m) or errors (N x m, optional rates/accels).
struct RawSeries {
  std::string source = "<memory>";
  std::vector<std::string> axes;
  Eigen::VectorXd time;
  Eigen::MatrixXd reference;       ///< N x m, or empty in error mode
  Eigen::MatrixXd state;           ///< N x m, or empty in error mode
  Eigen::MatrixXd error;           ///< N x m, or empty in positions mode
  Eigen::MatrixXd error_rate;      ///< optional N x m
  Eigen::MatrixXd error_accel;     ///< optional N x m
  Eigen::MatrixXd reference_rate;  ///< optional N x m (positions mode): ṙ, overrides the estimate
  Eigen::MatrixXd reference_accel;  ///< optional N x m (positions mode): r̈, overrides the estimate
  Eigen::MatrixXd input;            ///< optional N x p exogenous inputs (either mode)
  std::vector<std::string> input_names;  ///< p names (default input1..p)
};

/// Builds a Dataset from in-memory series (the monitor's windows, the Python
/// package's arrays, simulated logs): validates, segments and differentiates
/// as LoadCsv does.
[[nodiscard]] Dataset MakeDataset(const RawSeries& series, const LoadOptions& options = {});

/// Local polynomial (Savitzky–Golay) derivative estimate on uneven time
/// stamps: for each sample, a least-squares polynomial of `degree` fitted to
/// the samples within ±window/2 (at least degree+2 samples, within one
/// segment). Returns N x 3: smoothed value, first and second derivative.
[[nodiscard]] Eigen::MatrixXd LocalPolynomialDerivatives(const Eigen::VectorXd& time,
                                                         const Eigen::VectorXd& value,
                                                         const std::vector<Segment>& segments,
                                                         double window, int degree = 3);

/// Hex SHA-256 of a file's bytes (streamed).
[[nodiscard]] std::string Sha256File(const std::string& path);

}  // namespace lyapcert
