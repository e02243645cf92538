// Runs the --on-alert command without waiting for it.
#pragma once

#include <sys/types.h>

#include <map>
#include <string>
#include <vector>

namespace lyapcert::monitor {

class AlertRunner {
 public:
  explicit AlertRunner(std::string command) : command_(std::move(command)) {}
  ~AlertRunner();
  AlertRunner(const AlertRunner&) = delete;
  AlertRunner& operator=(const AlertRunner&) = delete;

  [[nodiscard]] bool enabled() const { return !command_.empty(); }
  /// Starts `/bin/sh -c command` with `variables` added to the environment,
  /// stdin from /dev/null and stdout sent to stderr. Returns an error
  /// message, empty on success.
  std::string Run(const std::map<std::string, std::string>& variables);
  /// Reaps finished commands; returns notes on those that failed.
  std::vector<std::string> Reap();
  /// Commands still running.
  [[nodiscard]] std::size_t running() const { return children_.size(); }

 private:
  std::string command_;
  std::vector<pid_t> children_;
};

}  // namespace lyapcert::monitor
