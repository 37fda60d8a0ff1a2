// Errors and warnings of libmocap.
//
// One policy for the whole library: bad input throws a typed mocap::Error (never an assert),
// parse errors carry the source name and the 1-based line and column where reading stopped,
// and a message that says what was expected. Recoverable oddities (a frame count that does not
// match the rows, a file of no frames) are collected as Warning values for the caller to print;
// the library itself prints nothing.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

namespace mocap {

// Base of every exception libmocap throws on bad input or a failed operation.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A file could not be opened, read or written.
class IoError : public Error {
 public:
  using Error::Error;
};

// Invalid arguments or options given by the caller (not the file's fault).
class UsageError : public Error {
 public:
  using Error::Error;
};

// Text input that does not follow its format. what() reads "file:line:col: message".
class ParseError : public Error {
 public:
  ParseError(std::string source, std::size_t line, std::size_t column, std::string message);
  const std::string& source() const { return source_; }
  std::size_t line() const { return line_; }
  std::size_t column() const { return column_; }
  // The message without the location prefix.
  const std::string& message() const { return message_; }

 private:
  std::string source_;
  std::size_t line_;
  std::size_t column_;
  std::string message_;
};

// A skeleton that a stage cannot work with (no joint map fits it, legs of zero length, joints
// without left/right partners). joint() is the index of the joint the fault is about, or -1
// for the skeleton as a whole; a caller that knows where the skeleton was read from turns
// that into a located message (the joint's line, or the ROOT's).
class SkeletonError : public Error {
 public:
  SkeletonError(int joint, const std::string& message) : Error(message), joint_(joint) {}
  int joint() const { return joint_; }

 private:
  int joint_;
};

// A recoverable oddity found while reading; line is 0 where it is not tied to a line.
struct Warning {
  std::string source;
  std::size_t line = 0;
  std::string message;
  std::string ToString() const;
};

using Warnings = std::vector<Warning>;

}  // namespace mocap
