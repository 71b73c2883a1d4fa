#include "pitlab/scenes/sun.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>

namespace pitlab::scenes {
namespace {
constexpr double kDeg = std::numbers::pi / 180;
double wrap360(double a) { return std::fmod(std::fmod(a, 360.0) + 360.0, 360.0); }
}  // namespace

double julian_day(const UtcTime& t) {
  int y = t.year, m = t.month;
  if (m <= 2) y -= 1, m += 12;
  const int a = y / 100, b = 2 - a + a / 4;
  const double day = t.day + (t.hour + (t.minute + t.second / 60.0) / 60.0) / 24.0;
  return std::floor(365.25 * (y + 4716)) + std::floor(30.6001 * (m + 1)) + day + b - 1524.5;
}

SunEquatorial sun_equatorial(double jd) {
  const double T = (jd - 2451545.0) / 36525.0;                                   // eq. 25.1
  const double L0 = wrap360(280.46646 + T * (36000.76983 + T * 0.0003032));      // 25.2
  const double M = wrap360(357.52911 + T * (35999.05029 - T * 0.0001537));       // 25.3
  const double C = (1.914602 - T * (0.004817 + T * 0.000014)) * std::sin(M * kDeg) +
                   (0.019993 - T * 0.000101) * std::sin(2 * M * kDeg) + 0.000289 * std::sin(3 * M * kDeg);
  const double omega = 125.04 - 1934.136 * T;
  const double lambda = L0 + C - 0.00569 - 0.00478 * std::sin(omega * kDeg);   // apparent longitude
  const double eps0 = 23.0 + (26.0 + (21.448 - T * (46.815 + T * (0.00059 - T * 0.001813))) / 60.0) / 60.0;  // 22.2
  const double eps = eps0 + 0.00256 * std::cos(omega * kDeg);                   // 25.8
  const double ra = std::atan2(std::cos(eps * kDeg) * std::sin(lambda * kDeg), std::cos(lambda * kDeg)) / kDeg;
  const double dec = std::asin(std::sin(eps * kDeg) * std::sin(lambda * kDeg)) / kDeg;
  return {wrap360(ra), dec};
}

SunHorizontal sun_position(const UtcTime& t, double lat_deg, double lon_deg) {
  const double jd = julian_day(t);
  const SunEquatorial eq = sun_equatorial(jd);
  const double T = (jd - 2451545.0) / 36525.0;
  // Greenwich mean sidereal time, Meeus eq. 12.4 (degrees).
  const double gmst = wrap360(280.46061837 + 360.98564736629 * (jd - 2451545.0) + T * T * (0.000387933 - T / 38710000.0));
  const double h = (gmst + lon_deg - eq.right_ascension_deg) * kDeg;  // local hour angle
  const double phi = lat_deg * kDeg, dec = eq.declination_deg * kDeg;
  const double elevation = std::asin(std::sin(phi) * std::sin(dec) + std::cos(phi) * std::cos(dec) * std::cos(h));
  // Azimuth from north, clockwise (Meeus eq. 13.5 measures from south; shifted by 180 degrees).
  const double az_south = std::atan2(std::sin(h), std::cos(h) * std::sin(phi) - std::tan(dec) * std::cos(phi));
  return {wrap360(az_south / kDeg + 180.0), elevation / kDeg};
}

Eigen::Vector3d enu_direction(double azimuth_deg, double elevation_deg) {
  const double az = azimuth_deg * std::numbers::pi / 180, el = elevation_deg * std::numbers::pi / 180;
  return {std::sin(az) * std::cos(el), std::cos(az) * std::cos(el), std::sin(el)};
}

Eigen::Vector3d moved_sun_direction(double azimuth_deg, double elevation_deg, const UtcTime& start, double t_s, double lat_deg,
                                    double lon_deg) {
  UtcTime t = start;
  t.second += t_s;  // Meeus' Julian day takes the seconds as a fraction of the day, any size
  const SunHorizontal h0 = sun_position(start, lat_deg, lon_deg), h = sun_position(t, lat_deg, lon_deg);
  return enu_direction(azimuth_deg + h.azimuth_deg - h0.azimuth_deg, elevation_deg + h.elevation_deg - h0.elevation_deg);
}

}  // namespace pitlab::scenes
