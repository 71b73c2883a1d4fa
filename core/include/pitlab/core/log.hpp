// Logging set-up: pitlab logs through spdlog's default logger to stderr ("[warn] message");
// stdout is reserved for results so that it can be piped.
#pragma once

#include <string_view>

namespace pitlab {

// level: trace, debug, info, warn, error, off. Throws std::invalid_argument for other names.
void setup_logging(std::string_view level);

}  // namespace pitlab
