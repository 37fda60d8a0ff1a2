#include "mocap/error.h"

#include <utility>

namespace mocap {

static std::string Locate(const std::string& source, std::size_t line, std::size_t column,
                          const std::string& message) {
  std::string s = source.empty() ? std::string("<input>") : source;
  if (line > 0) {
    s += ':' + std::to_string(line);
    if (column > 0) s += ':' + std::to_string(column);
  }
  return s + ": " + message;
}

ParseError::ParseError(std::string source, std::size_t line, std::size_t column,
                       std::string message)
    : Error(Locate(source, line, column, message)),
      source_(std::move(source)),
      line_(line),
      column_(column),
      message_(std::move(message)) {}

std::string Warning::ToString() const { return Locate(source, line, 0, "warning: " + message); }

}  // namespace mocap
