// lyapcert — the one error type for bad input.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>

namespace lyapcert {

/// Thrown for every kind of bad input (files, columns, cells, options,
/// certificates). The message names the file, line, column and offending
/// value where they are known.
/// Internal invariants are not InputErrors: they abort.
class InputError : public std::runtime_error {
 public:
  /// `file` may be empty (an option, not a file); `line` and `column` are
  /// 1-based, 0 when not applicable.
  InputError(std::string file, std::size_t line, std::string column, std::string message);
  explicit InputError(std::string message);

  const std::string& file() const noexcept { return file_; }
  std::size_t line() const noexcept { return line_; }
  const std::string& column() const noexcept { return column_; }

 private:
  std::string file_;
  std::size_t line_ = 0;
  std::string column_;
};

}  // namespace lyapcert
