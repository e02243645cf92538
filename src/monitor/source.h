// Line sources for the monitor: a followed file, a file descriptor (stdin),
// a TCP listener. All are polled with a timeout so that the caller can check
// its stop flag, pace a replay and merge evaluations when behind.
#pragma once

#include <sys/types.h>

#include <cstddef>
#include <memory>
#include <string>

#include "data/csv_format.h"

namespace lyapcert {
struct ColumnSpec;  // lyapcert/dataset.h (not included: Eigen after <resolv.h> breaks)
}  // namespace lyapcert

namespace lyapcert::monitor {

/// Longest line a source buffers: the CSV reader's limit (docs/data.md).
using data::kMaxLineBytes;

class LineSource {
 public:
  enum class Event {
    kLine,     ///< *line holds one line (without '\n')
    kRestart,  ///< a new stream begins: a header comes next
    kIdle,     ///< nothing arrived within the timeout
    kEnd,      ///< the source has ended for good
  };

  virtual ~LineSource() = default;
  /// Waits at most `timeout_ms` for the next event.
  virtual Event Next(std::string* line, int timeout_ms) = 0;
  /// True if another complete line is already buffered (the reader is behind).
  [[nodiscard]] virtual bool Backlog() const = 0;
  /// Messages for the human stream (restarts, dropped clients), then cleared.
  [[nodiscard]] std::string TakeNotice();

 protected:
  /// Splits buffered bytes into lines; returns true and one line if complete.
  bool PopLine(std::string* line);
  [[nodiscard]] bool HasCompleteLine() const;
  /// Buffers bytes read. A line longer than kMaxLineBytes is dropped (with a
  /// notice) up to its newline: memory stays bounded whatever arrives.
  void Append(const char* data, std::size_t size);
  /// Hands out a final unterminated line, if any (end of a stream).
  bool PopPartial(std::string* line);
  void DiscardBuffer() {
    buffer_.clear();
    offset_ = 0;
    scanned_ = 0;
    skipping_ = false;
  }
  void Notice(const std::string& text);

 private:
  std::string buffer_;
  std::size_t offset_ = 0;   // start of the first line not handed out
  std::size_t scanned_ = 0;  // no '\n' in [offset_, scanned_): each byte is searched once
  bool skipping_ = false;    // dropping the rest of an overlong line
  std::size_t skipped_lines_ = 0;
  std::string notice_;
};

/// A file read from the start. `follow`: at its end wait for more (like
/// `tail -F`), restarting from the start when it is truncated or replaced
/// (rotation); otherwise the end of the file ends the source.
std::unique_ptr<LineSource> OpenFileSource(const std::string& path, bool follow);

/// A PX4 ULog file, read whole: the series `columns` names, aligned as
/// LoadLog aligns them, as CSV lines (a header with a time column, then one
/// row per state sample). Throws InputError as LoadLog does.
std::unique_ptr<LineSource> OpenUlogSource(const std::string& path, const ColumnSpec& columns);

/// Standard input (or any readable descriptor); its end ends the source.
std::unique_ptr<LineSource> OpenDescriptorSource(int fd);

/// Listens on "HOST:PORT" (IPv4; "PORT" alone means 127.0.0.1). Each new
/// connection is a new stream (and replaces the current one); the source
/// never ends by itself. `*bound_port` receives the port actually bound.
std::unique_ptr<LineSource> OpenTcpSource(const std::string& address, int* bound_port);

/// Splits "HOST:PORT" ("PORT" alone: 127.0.0.1). Throws InputError naming
/// `what` (an option name) and the value.
/// True for an address only this machine can reach (127.0.0.0/8, ::1,
/// localhost): the dashboard and the row listener have no authentication.
[[nodiscard]] bool IsLoopbackHost(const std::string& host);

void ParseAddress(const std::string& address, const std::string& what, std::string* host,
                  int* port);

}  // namespace lyapcert::monitor
