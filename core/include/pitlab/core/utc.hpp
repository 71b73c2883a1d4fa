// UTC times as flights and scenes give them (ISO 8601, "2024-09-15T08:00:00Z"): shared by the
// sun's position (scenes/sun.hpp) and a flight's start time (sim/survey.hpp).
#pragma once

#include <string>

namespace pitlab {

struct UtcTime {
  int year = 2000, month = 1, day = 1, hour = 12, minute = 0;
  double second = 0.0;
};
// Parses "YYYY-MM-DDTHH:MM[:SS[.s]][Z]"; throws std::invalid_argument with the reason (a field out
// of range, a day past its month's end, a time zone other than UTC).
UtcTime parse_utc(const std::string& iso8601);

}  // namespace pitlab
