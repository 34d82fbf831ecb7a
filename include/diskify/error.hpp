#pragma once
/// \file error.hpp
/// The one exception type Diskify throws. Tools catch it in `main`, print `what()` and exit
/// non-zero.

#include <stdexcept>
#include <string>

namespace diskify {

enum class ErrorCode {
  io,              ///< a file could not be opened, read, written or renamed
  parse,           ///< a file is malformed or truncated
  invalid_input,   ///< the content is unusable (no faces, NaN coordinates, bad indices)
  invalid_option,  ///< an option value is out of range
  topology,        ///< a topological invariant was violated (a bug: never returned silently)
  solver,          ///< a linear solve failed
  internal         ///< anything else that should not happen
};

/// Human-readable name of a code, e.g. "invalid input".
inline const char* to_string(ErrorCode code) {
  switch (code) {
    case ErrorCode::io:
      return "i/o error";
    case ErrorCode::parse:
      return "parse error";
    case ErrorCode::invalid_input:
      return "invalid input";
    case ErrorCode::invalid_option:
      return "invalid option";
    case ErrorCode::topology:
      return "topology error";
    case ErrorCode::solver:
      return "solver error";
    case ErrorCode::internal:
      return "internal error";
  }
  return "error";
}

class Error : public std::runtime_error {
 public:
  Error(ErrorCode code, const std::string& message) : std::runtime_error(message), code_(code) {}
  ErrorCode code() const { return code_; }

 private:
  ErrorCode code_;
};

}  // namespace diskify
