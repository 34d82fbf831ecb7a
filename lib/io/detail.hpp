#pragma once
// What the readers of lib/io/ share: the error helper, number and token parsing, the line
// reader, and the entry point of each format's parser (defined in obj.cpp, off.cpp, ply.cpp and
// stl.cpp; read.cpp dispatches to them). Private to the library. The helpers are inline so that
// the parsers' inner loops can inline them, as when they lived in one file.

#include <cctype>
#include <charconv>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <string>
#include <system_error>
#include <vector>

#include "diskify/error.hpp"
#include "diskify/io.hpp"

namespace diskify::io_detail {

[[noreturn]] inline void fail(ErrorCode code, const std::string& path, const std::string& what) {
  throw Error(code, path + ": " + what);
}

inline std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

inline bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v';
}

/// Parses a double at [p, end) (no leading blanks). Accepts a leading '+', "nan" and "inf"
/// (returned as such: the caller checks finiteness); an overflowing literal becomes +-inf and
/// an underflowing one is rounded like strtod does. Returns false if there is no number or it is
/// followed by something other than a blank, a '#' (comment) or the end.
inline bool parse_double(const char*& p, const char* end, double& out) {
  const char* q = p;
  if (q + 1 < end && *q == '+' && q[1] != '-' && q[1] != '+') ++q;
  auto r = std::from_chars(q, end, out);
  if (r.ec == std::errc::result_out_of_range) {
    std::string copy(q, r.ptr);
    out = std::strtod(copy.c_str(), nullptr);  // +-HUGE_VAL on overflow, tiny or 0 on underflow
  } else if (r.ec != std::errc()) {
    return false;
  }
  if (r.ptr < end && !is_space(*r.ptr) && *r.ptr != '\n' && *r.ptr != '#') return false;
  p = r.ptr;
  return true;
}

/// Parses a (signed) integer token; true if it is followed by a blank, '/', '#', '\n' or the
/// end.
inline bool parse_int(const char*& p, const char* end, long long& out) {
  const char* q = p;
  if (q + 1 < end && *q == '+' && q[1] != '-' && q[1] != '+') ++q;
  auto r = std::from_chars(q, end, out);
  if (r.ec != std::errc()) return false;
  if (r.ptr < end && !is_space(*r.ptr) && *r.ptr != '\n' && *r.ptr != '/' && *r.ptr != '#')
    return false;
  p = r.ptr;
  return true;
}

inline const char* skip_blanks(const char* p, const char* end) {
  while (p < end && is_space(*p)) ++p;
  return p;
}

inline std::string quote_token(const char* p, const char* end) {
  const char* q = p;
  while (q < end && !is_space(*q) && *q != '\n' && q - p < 40) ++q;
  return "'" + std::string(p, q) + "'";
}

/// Iterates over the lines of a buffer, counting line numbers (1-based).
class LineReader {
 public:
  LineReader(const std::string& data, std::size_t start = 0)
      : p_(data.data() + start), end_(data.data() + data.size()) {}
  /// Next line without its '\n' (a '\r' before it stays: callers treat it as a blank).
  bool next(const char*& b, const char*& e) {
    if (p_ >= end_) return false;
    b = p_;
    const void* nl = std::memchr(p_, '\n', static_cast<std::size_t>(end_ - p_));
    e = nl ? static_cast<const char*>(nl) : end_;
    p_ = nl ? e + 1 : end_;
    ++line_;
    return true;
  }
  int line() const { return line_; }

 private:
  const char* p_;
  const char* end_;
  int line_ = 0;
};

inline std::string non_finite_message(std::size_t vertex, int line) {
  std::string s = "vertex " + std::to_string(vertex);
  if (line > 0) s += " (line " + std::to_string(line) + ")";
  return s + " has a non-finite coordinate";
}

/// What read_obj captures besides the soup when read_uv_obj asks for it.
struct ObjTexcoords {
  std::vector<Vec2> uvs;       ///< `vt` lines in file order (u, v; v = 0 when absent)
  std::vector<int> corner_uv;  ///< per entry of soup.face_indices: 0-based vt index, -1 if none
  std::vector<int> uv_line;    ///< per corner_uv entry, its line (for the final range check)
};

/// The OBJ parser of read_soup and read_uv_obj. With `tex` null, `vt` lines and the "/vt/vn"
/// part of face corners are skipped unread, exactly as read_soup always did; with `tex`, they are
/// parsed and validated (malformed values, index 0, out-of-range and relative indices).
Soup read_obj(const std::string& path, const std::string& data, ObjTexcoords* tex = nullptr);

/// The ascii OFF parser ([ST][C][N]OFF); binary OFF is rejected.
Soup read_off(const std::string& path, const std::string& data);

/// The PLY parser (ascii, binary of either byte order; any elements and properties).
Soup read_ply(const std::string& path, const std::string& data);

/// The STL parser (binary or ascii), vertices welded by exact coordinate.
Soup read_stl(const std::string& path, const std::string& data);

}  // namespace diskify::io_detail
