#include "lyapcert/error.h"

#include <utility>

namespace lyapcert {
namespace {

std::string Compose(const std::string& file, std::size_t line, const std::string& column,
                    const std::string& message) {
  std::string where = file;
  if (line > 0) where += (where.empty() ? "line " : ":") + std::to_string(line);
  if (!column.empty()) where += (where.empty() ? "column '" : ", column '") + column + "'";
  return where.empty() ? message : where + ": " + message;
}

}  // namespace

// NOLINTNEXTLINE(performance-unnecessary-value-param): the public signature, kept
InputError::InputError(std::string file, std::size_t line, std::string column, std::string message)
    : std::runtime_error(Compose(file, line, column, message)),
      file_(std::move(file)),
      line_(line),
      column_(std::move(column)) {}

// NOLINTNEXTLINE(performance-unnecessary-value-param): the public signature, kept
InputError::InputError(std::string message) : std::runtime_error(message) {}

}  // namespace lyapcert
