#include "pitlab/core/error.hpp"

namespace pitlab {

std::string Location::format() const {
  std::string out = file.empty() ? std::string("<input>") : file;
  if (line > 0) {
    out += ':' + std::to_string(line);
    if (column > 0) out += ':' + std::to_string(column);
  }
  if (!detail.empty()) out += ": " + detail;
  return out;
}

InputError::InputError(Location where, const std::string& message)
    : Error(where.format() + ": " + message), where_(std::move(where)), message_(message) {}

}  // namespace pitlab
