#pragma once

#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>

#include "io/detail/decimal_parse.hpp"
#include "meshlod/core/error.hpp"

namespace meshlod::io_detail {

/// A forward cursor over text that knows its line, shared by the OBJ, OFF, ASCII PLY and ASCII STL parsers.
/// Numbers are parsed with std::from_chars (locale-free, no allocation, the fastest standard parser), doubles with
/// parse_decimal (the same results, faster on short decimals); a leading '+' is accepted. Lines end with "\n" or "\r\n"; '\r' counts as a blank.
class TextCursor {
 public:
  TextCursor(std::span<const std::byte> data, const std::string& name)
      : p_(reinterpret_cast<const char*>(data.data())), begin_(p_), end_(p_ + data.size()), name_(name) {}

  [[nodiscard]] bool at_end() const { return p_ >= end_; }
  [[nodiscard]] std::uint64_t line() const { return line_; }
  /// Numbers lines from `line` on: a piece of a larger text starts at that text's line.
  void set_line(std::uint64_t line) { line_ = line; }
  [[nodiscard]] const char* position() const { return p_; }
  [[nodiscard]] std::size_t offset() const { return static_cast<std::size_t>(p_ - begin_); }
  [[nodiscard]] std::size_t remaining() const { return static_cast<std::size_t>(end_ - p_); }
  [[nodiscard]] const char* end_of_text() const { return end_; }
  [[nodiscard]] char peek() const { return p_ < end_ ? *p_ : '\0'; }
  void advance(std::size_t n = 1) { p_ += n; }

  static bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }
  static bool is_space(char c) { return is_blank(c) || c == '\n'; }

  /// Skips spaces and tabs on the current line, and line continuations when they are enabled.
  void skip_blanks() {
    while (p_ < end_ && is_blank(*p_)) ++p_;
    while (continuations_ && skip_continuation()) {
      while (p_ < end_ && is_blank(*p_)) ++p_;
    }
  }
  /// True before a line continuation (a backslash ending the line) when they are enabled.
  [[nodiscard]] bool at_continuation() const { return continuations_ && continuation_length() != 0; }
  /// True at the end of the line (or file) after skipping blanks; `comment` (if non-zero) also ends the line.
  [[nodiscard]] bool at_eol(char comment = '\0') {
    skip_blanks();
    return p_ >= end_ || *p_ == '\n' || (comment != '\0' && *p_ == comment);
  }
  /// Moves past the next newline (or to the end).
  void next_line() {
    while (p_ < end_ && *p_ != '\n') ++p_;
    if (p_ < end_) {
      ++p_;
      ++line_;
    }
  }
  /// Skips blanks, newlines and `comment`-to-end-of-line comments, counting lines.
  void skip_space(char comment = '\0') {
    while (p_ < end_) {
      const char c = *p_;
      if (c == '\n') {
        ++line_;
        ++p_;
      } else if (is_blank(c)) {
        ++p_;
      } else if (comment != '\0' && c == comment) {
        while (p_ < end_ && *p_ != '\n') ++p_;
      } else {
        break;
      }
    }
  }
  /// The next run of non-space characters on the current line (empty at the end of the line).
  std::string_view word() {
    skip_blanks();
    const char* start = p_;
    while (p_ < end_ && !is_space(*p_)) ++p_;
    return {start, static_cast<std::size_t>(p_ - start)};
  }
  /// The rest of the current line without leading blanks and the line end; the cursor stays before the '\n'.
  std::string_view rest_of_line() {
    skip_blanks();
    const char* start = p_;
    while (p_ < end_ && *p_ != '\n') ++p_;
    const char* stop = p_;
    while (stop > start && is_blank(stop[-1])) --stop;
    return {start, static_cast<std::size_t>(stop - start)};
  }

  /// Parses a number at the cursor (after blanks on the same line). Returns false, cursor unchanged, if none.
  template <typename T>
  bool try_number(T& value) {
    skip_blanks();
    const char* s = p_;
    if (s < end_ && *s == '+') ++s;
    const auto [ptr, ec] = parse(s, value);
    if (ec != std::errc{} || (ptr < end_ && !is_space(*ptr) && !is_terminator(*ptr))) return false;
    p_ = ptr;
    return true;
  }
  /// Parses a decimal integer (optional sign, at most 18 digits) faster than from_chars' generic path: the hot
  /// loop of OBJ faces. Returns false, cursor unchanged, if there is none.
  bool try_integer(long long& value) {
    skip_blanks();
    const char* s = p_;
    bool negative = false;
    if (s < end_ && (*s == '-' || *s == '+')) {
      negative = *s == '-';
      ++s;
    }
    const char* digits = s;
    long long v = 0;
    while (s < end_ && static_cast<unsigned char>(*s - '0') < 10 && s - digits < 18) {
      v = v * 10 + (*s - '0');
      ++s;
    }
    if (s == digits || (s < end_ && !is_space(*s) && !is_terminator(*s))) return false;
    value = negative ? -v : v;
    p_ = s;
    return true;
  }

  /// Parses a number or throws "expected WHAT".
  template <typename T>
  T number(const char* what) {
    T value{};
    if (!try_number(value)) fail_expected(what);
    return value;
  }
  /// Parses a finite floating-point coordinate or throws.
  double coordinate(const char* what) {
    const double value = number<double>(what);
    if (!std::isfinite(value)) fail(std::string("non-finite ") + what);
    return value;
  }

  [[noreturn]] void fail(const std::string& reason) const { throw IoError(name_, FileLocation{line_, {}}, reason); }
  [[noreturn]] void fail_expected(const char* what) const {
    const char* stop = p_;
    while (stop < end_ && stop - p_ < 24 && !is_space(*stop)) ++stop;
    if (p_ >= end_) fail(std::string("expected ") + what + ", found the end of the file");
    if (stop == p_) fail(std::string("expected ") + what + ", found the end of the line");
    fail(std::string("expected ") + what + ", found '" + std::string(p_, stop) + "'");
  }

  /// Characters that may directly follow a number: OBJ's '/' in "1/2/3", '#' starting a comment.
  void set_terminators(std::string_view terminators) { terminators_ = terminators; }
  /// OBJ joins a line ending in a backslash with the next one; the other formats have no such rule.
  void enable_line_continuations() { continuations_ = true; }

 private:
  template <typename T>
  std::from_chars_result parse(const char* s, T& value) const {
    if constexpr (std::is_same_v<T, double>) {
      return parse_decimal(s, end_, value);
    } else {
      return std::from_chars(s, end_, value);
    }
  }
  [[nodiscard]] bool is_terminator(char c) const {
    return terminators_.find(c) != std::string_view::npos || (continuations_ && c == '\\');
  }
  /// Length of the "\\\n" or "\\\r\n" at the cursor, 0 if there is none.
  [[nodiscard]] std::size_t continuation_length() const {
    if (p_ >= end_ || *p_ != '\\') return 0;
    if (p_ + 1 < end_ && p_[1] == '\n') return 2;
    if (p_ + 2 < end_ && p_[1] == '\r' && p_[2] == '\n') return 3;
    return 0;
  }
  bool skip_continuation() {
    const std::size_t n = continuation_length();
    if (n == 0) return false;
    p_ += n;
    ++line_;
    return true;
  }

  const char* p_;
  const char* begin_;
  const char* end_;
  const std::string& name_;
  std::uint64_t line_ = 1;
  std::string_view terminators_ = "#";
  bool continuations_ = false;
};

}  // namespace meshlod::io_detail
