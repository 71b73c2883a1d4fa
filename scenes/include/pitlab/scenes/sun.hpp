// The sun's position for a scene's lighting, from a UTC date and time and the anchor's latitude and
// longitude, by the low-precision solar coordinates of Meeus, "Astronomical Algorithms" (2nd ed.,
// 1998), chapter 25 (about 0.01 degree), as used by NOAA's solar calculator. No refraction.
#pragma once

#include <Eigen/Core>
#include <string>

#include "pitlab/core/utc.hpp"

namespace pitlab::scenes {

using pitlab::parse_utc;  // core/utc.hpp
using pitlab::UtcTime;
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

// The unit vector in local ENU (x east, y north, z up) towards azimuth `azimuth_deg` (clockwise
// from north) and elevation `elevation_deg` (above the horizon): a scene's sun for POV-Ray.
Eigen::Vector3d enu_direction(double azimuth_deg, double elevation_deg);

// Sun motion along a flight (sim's effects.sun_motion): the direction of a sun that stood at
// (azimuth_deg, elevation_deg) at `start`, `t_s` seconds later, moved by as much as the real sun
// moves at (lat_deg, lon_deg) in that time (sun_position at both times), so a scene keeps its
// lighting at the first image and the shadows turn from there.
Eigen::Vector3d moved_sun_direction(double azimuth_deg, double elevation_deg, const UtcTime& start, double t_s, double lat_deg,
                                    double lon_deg);

}  // namespace pitlab::scenes
