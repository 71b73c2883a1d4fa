#include "pitlab/core/error.hpp"

namespace pitlab {

// Without a file (an estimator's check of data or options it was handed) the message stands
// alone: the caller that knows the file or the option adds it, and a placeholder such as
// "<input>" would name neither.
std::string Location::format() const {
  std::string out = file;
  if (line > 0) {
    out += (out.empty() ? "line " : ":") + std::to_string(line);
    if (column > 0) out += ':' + std::to_string(column);
  }
  if (!detail.empty()) out += (out.empty() ? "" : ": ") + detail;
  return out;
}

InputError::InputError(Location where, const std::string& message)
    : Error(where.format().empty() ? message : where.format() + ": " + message), where_(std::move(where)), message_(message) {}

}  // namespace pitlab
