// Byte scanner for the BVH reader: a cursor over the input that knows its line and column.
//
// Line ends are LF, CR or CRLF (mixed within a file); each counts as one line. Columns are
// 1-based and count UTF-8 code points (a tab is one column). Blanks are space, tab, VT and FF.
// Nothing here allocates; errors are thrown as mocap::ParseError at the cursor or a given
// position on the current line.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

#include "mocap/error.h"

namespace mocap::detail {

inline bool IsBlank(char c) { return c == ' ' || c == '\t' || c == '\v' || c == '\f'; }
inline bool IsLineEnd(char c) { return c == '\n' || c == '\r'; }
inline bool IsSpace(char c) { return IsBlank(c) || IsLineEnd(c); }

class BvhScanner {
 public:
  BvhScanner(std::string_view text, std::string source)
      : p_(text.data()),
        end_(text.data() + text.size()),
        line_start_(p_),
        source_(std::move(source)) {
    // A UTF-8 byte order mark is not part of the text.
    if (text.size() >= 3 && static_cast<unsigned char>(p_[0]) == 0xEF &&
        static_cast<unsigned char>(p_[1]) == 0xBB && static_cast<unsigned char>(p_[2]) == 0xBF) {
      p_ += 3;
      line_start_ = p_;
    }
  }

  const char*& pos() { return p_; }
  const char* end() const { return end_; }
  bool AtEnd() const { return p_ >= end_; }
  std::size_t line() const { return line_; }
  const std::string& source() const { return source_; }
  std::size_t remaining() const { return static_cast<std::size_t>(end_ - p_); }

  // Column of `at`, which must lie on the current line.
  std::size_t ColumnOf(const char* at) const {
    std::size_t col = 1;
    for (const char* q = line_start_; q < at && q < end_; ++q)
      if ((static_cast<unsigned char>(*q) & 0xC0) != 0x80) ++col;
    return col;
  }

  [[noreturn]] void FailAt(const char* at, const std::string& message) const {
    throw ParseError(source_, line_, ColumnOf(at), message);
  }
  [[noreturn]] void Fail(const std::string& message) const { FailAt(p_, message); }

  void SkipBlanks() {
    while (p_ < end_ && IsBlank(*p_)) ++p_;
  }
  // Consumes one line end at the cursor (which must be on one).
  void NewLine() {
    if (*p_ == '\r') {
      ++p_;
      if (p_ < end_ && *p_ == '\n') ++p_;
    } else {
      ++p_;
    }
    ++line_;
    line_start_ = p_;
  }
  // Skips blanks and line ends.
  void SkipSpace() {
    for (;;) {
      while (p_ < end_ && IsBlank(*p_)) ++p_;
      if (p_ < end_ && IsLineEnd(*p_))
        NewLine();
      else
        return;
    }
  }
  // Next whitespace-delimited word, after skipping blanks and line ends; empty at the end.
  std::string_view Word() {
    SkipSpace();
    const char* s = p_;
    while (p_ < end_ && !IsSpace(*p_)) ++p_;
    return {s, static_cast<std::size_t>(p_ - s)};
  }
  // The rest of the current line with blanks trimmed at both ends; leaves the cursor on the
  // line end.
  std::string_view RestOfLine() {
    SkipBlanks();
    const char* s = p_;
    while (p_ < end_ && !IsLineEnd(*p_)) ++p_;
    const char* e = p_;
    while (e > s && IsBlank(e[-1])) --e;
    return {s, static_cast<std::size_t>(e - s)};
  }
  // Quoted excerpt of the text at `at` for messages ("'abc'", "end of input").
  std::string Excerpt(const char* at) const {
    if (at >= end_) return "end of input";
    if (IsLineEnd(*at)) return "end of line";
    const char* e = at;
    while (e < end_ && !IsSpace(*e) && e - at < 24) ++e;
    return "'" + std::string(at, e) + "'";
  }

 private:
  const char* p_;
  const char* end_;
  const char* line_start_;
  std::size_t line_ = 1;
  std::string source_;
};

}  // namespace mocap::detail
