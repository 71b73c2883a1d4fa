#include "pitlab/core/utc.hpp"

#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace pitlab {

UtcTime parse_utc(const std::string& s) {
  UtcTime t;
  char tee = 0;
  int n = 0;
  const int got = std::sscanf(s.c_str(), "%4d-%2d-%2d%c%2d:%2d%n", &t.year, &t.month, &t.day, &tee, &t.hour, &t.minute, &n);
  if (got < 6 || (tee != 'T' && tee != ' ')) throw std::invalid_argument("'" + s + "' is not a UTC time like 2024-06-21T10:30:00Z");
  std::string rest = s.substr(static_cast<std::size_t>(n));
  if (!rest.empty() && rest[0] == ':') {
    char* end = nullptr;
    t.second = std::strtod(rest.c_str() + 1, &end);
    rest = end;
  }
  if (!(rest.empty() || rest == "Z")) throw std::invalid_argument("'" + s + "': only UTC times (ending in Z) are accepted");
  if (t.month < 1 || t.month > 12 || t.day < 1 || t.day > 31 || t.hour < 0 || t.hour > 23 || t.minute < 0 || t.minute > 59 ||
      !(t.second >= 0 && t.second < 61))
    throw std::invalid_argument("'" + s + "' has a field out of range");
  static constexpr int kDays[] = {31, 29, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  const bool leap = (t.year % 4 == 0 && t.year % 100 != 0) || t.year % 400 == 0;
  if (t.day > kDays[t.month - 1] || (t.month == 2 && t.day == 29 && !leap))
    throw std::invalid_argument("'" + s + "': that month has no day " + std::to_string(t.day));
  return t;
}

}  // namespace pitlab
