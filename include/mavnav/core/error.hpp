// Errors raised by the mavnav library.
//
// The library never prints and never exits: it reports bad input (malformed files, NaN,
// out-of-range numbers, maps too large for the memory limit) by throwing mavnav::Error, whose kind
// lets a caller (the CLI) map it to an exit code, and whose message names the file or argument and
// the problem.
#pragma once

#include <stdexcept>
#include <string>

namespace mavnav {

enum class ErrorKind {
  kBadInput,       // malformed file, invalid number, argument out of range
  kResourceLimit,  // the request would exceed a configured memory limit
  kIo,             // a file could not be opened, read or written
};

class Error : public std::runtime_error {
 public:
  Error(ErrorKind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
  [[nodiscard]] ErrorKind kind() const { return kind_; }

 private:
  ErrorKind kind_;
};

}  // namespace mavnav
