// Solar position against Meeus, "Astronomical Algorithms" (2nd ed.): Example 7.a (Julian day) and
// Example 25.a (the Sun's apparent right ascension and declination on 1992 October 13.0 TD).
#include <cmath>

#include "../core/test_util.hpp"
#include "pitlab/scenes/sun.hpp"

namespace pitlab::scenes {
namespace {

TEST(Sun, JulianDayMatchesMeeus) {
  EXPECT_NEAR(julian_day({1957, 10, 4, 19, 26, 24.0}), 2436116.31, 1e-6);  // Example 7.a: 1957 Oct 4.81
  EXPECT_NEAR(julian_day({2000, 1, 1, 12, 0, 0.0}), 2451545.0, 1e-9);      // J2000.0
  EXPECT_NEAR(julian_day({1992, 10, 13, 0, 0, 0.0}), 2448908.5, 1e-9);     // Example 25.a
}

TEST(Sun, ApparentPositionMatchesMeeusExample25a) {
  // RA 13h13m31.4s = 198.38083 deg, declination -7 deg 47' 06" = -7.78507 deg. The low-precision
  // method is good to ~0.01 deg; TD - UT (~1 min in 1992) moves the Sun by < 0.001 deg.
  const SunEquatorial s = sun_equatorial(2448908.5);
  EXPECT_NEAR(s.right_ascension_deg, 198.38083, 0.01);
  EXPECT_NEAR(s.declination_deg, -7.78507, 0.01);
}

TEST(Sun, NoonElevationIsColatitudePlusDeclination) {
  // Over one day at 47.5 N 19.0 E, the highest sun stands due south at 90 - lat + dec.
  const double lat = 47.5, lon = 19.0;
  double best = -90, best_az = 0;
  for (int minute = 0; minute < 24 * 60; ++minute) {
    const SunHorizontal p = sun_position({2024, 6, 21, minute / 60, minute % 60, 0.0}, lat, lon);
    if (p.elevation_deg > best) best = p.elevation_deg, best_az = p.azimuth_deg;
  }
  const double dec = sun_equatorial(julian_day({2024, 6, 21, 10, 45, 0.0})).declination_deg;
  EXPECT_NEAR(best, 90 - lat + dec, 0.01);
  EXPECT_NEAR(best_az, 180.0, 0.5);  // one-minute sampling: 0.25 deg of hour angle
  EXPECT_LT(sun_position({2024, 6, 21, 23, 0, 0.0}, lat, lon).elevation_deg, 0.0);  // night
}

TEST(Sun, ParsesUtcTimes) {
  const UtcTime t = parse_utc("2024-06-21T09:30:15.5Z");
  EXPECT_EQ(t.year, 2024);
  EXPECT_EQ(t.minute, 30);
  EXPECT_DOUBLE_EQ(t.second, 15.5);
  EXPECT_THROW(parse_utc("21/06/2024"), std::invalid_argument);
  EXPECT_THROW(parse_utc("2024-06-21T09:30:00+02:00"), std::invalid_argument);
  EXPECT_THROW(parse_utc("2024-13-21T09:30Z"), std::invalid_argument);
  // Days past their month's end (the Gregorian leap rule: 2024 and 2000 leap, 1900 and 2023 not).
  EXPECT_NO_THROW(parse_utc("2024-02-29T00:00Z"));
  EXPECT_NO_THROW(parse_utc("2000-02-29T00:00Z"));
  EXPECT_THROW(parse_utc("2023-02-29T00:00Z"), std::invalid_argument);
  EXPECT_THROW(parse_utc("1900-02-29T00:00Z"), std::invalid_argument);
  EXPECT_THROW(parse_utc("2024-04-31T00:00Z"), std::invalid_argument);
  EXPECT_THROW(parse_utc("2024-06-21T-1:30Z"), std::invalid_argument);
}

}  // namespace
}  // namespace pitlab::scenes
