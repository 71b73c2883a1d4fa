// The sun's position for a scene's lighting, from a UTC date and time and the anchor's latitude and
// longitude, by the low-precision solar coordinates of Meeus, "Astronomical Algorithms" (2nd ed.,
// 1998), chapter 25 (about 0.01 degree), as used by NOAA's solar calculator. No refraction.
#pragma once

#include <string>

namespace pitlab::scenes {

struct UtcTime {
  int year = 2000, month = 1, day = 1, hour = 12, minute = 0;
  double second = 0.0;
};
// Parses "YYYY-MM-DDTHH:MM[:SS[.s]][Z]"; throws std::invalid_argument with the reason.
UtcTime parse_utc(const std::string& iso8601);
double julian_day(const UtcTime& t);  // Meeus eq. 7.1, Gregorian calendar

struct SunEquatorial {
  double right_ascension_deg, declination_deg;  // apparent, of date
};
SunEquatorial sun_equatorial(double julian_day);

struct SunHorizontal {
  double azimuth_deg;    // clockwise from north, [0, 360)
  double elevation_deg;  // above the horizon (negative at night)
};
SunHorizontal sun_position(const UtcTime& t, double lat_deg, double lon_deg);

}  // namespace pitlab::scenes
