// Error types shared by every pitlab stage.
//
// Bad input (a malformed file, an invalid config value, too few points) throws one of these; an
// algorithmic outcome (no convergence, too few inliers found) is data in the stage's result instead.
// Every message is one line and names the file and the place in it, so the CLI can print it as is.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <utility>

namespace pitlab {

// Where in an input something went wrong. Any part may be empty/zero; `format` prints what is known
// as `file:line:column: detail`, the convention compilers and editors understand.
struct Location {
  Location() = default;
  Location(std::string file_, std::size_t line_ = 0, std::size_t column_ = 0, std::string detail_ = {})
      : file(std::move(file_)), line(line_), column(column_), detail(std::move(detail_)) {}

  std::string file;
  std::size_t line = 0;    // 1-based; 0 = unknown
  std::size_t column = 0;  // 1-based; 0 = unknown
  std::string detail;      // e.g. "vertex 1234", "key 'scene.pool.length_m'", "column 'z'"

  std::string format() const;
};

// Base of all pitlab errors: a runtime failure the user can act on (CLI exit code 1).
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Malformed or invalid input. what() is "<location>: <message>".
class InputError : public Error {
 public:
  InputError(Location where, const std::string& message);
  const Location& where() const { return where_; }
  const std::string& message() const { return message_; }

 private:
  Location where_;
  std::string message_;
};

}  // namespace pitlab
