// Illumination that changes along a flight: cloud shadows drifting with the wind over the ground.
//
// Model: a Boolean model of discs (the clouds' shadows on the ground, in the scene's ENU plane),
// centres uniform (a Poisson count), radii uniform in [0.5, 1.5] x size_m, drifting with the wind.
// A point in shadow receives only the diffuse skylight: its brightness is (1 - darkness) of the
// sunlit value (darkness ~0.5-0.7 under cumulus: the direct beam is 50-80 % of the global
// irradiance on a clear day, Iqbal, "An Introduction to Solar Radiation", 1983). The edge is a
// penumbra 0.3 r wide (a smoothstep). The disc density lambda sets the expected covered fraction,
// cover = 1 - exp(-lambda pi E[r^2]) (the Boolean model's coverage, e.g. Chiu et al.,
// "Stochastic Geometry and its Applications", 2013, sec. 3.1).
// The field is fixed in the world and moves as a whole, so each image sees it at its own time:
// the same ground is sunlit in one image and shaded in the next, what matching has to survive.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "pitlab/core/camera.hpp"
#include "pitlab/core/config.hpp"
#include "pitlab/core/pose.hpp"
#include "pitlab/core/ray_caster.hpp"

namespace pitlab::sim {

struct CloudShadowSettings {
  double cover = 0.0;           // expected fraction of the ground in shadow, [0, 0.9]; 0 = off
  double size_m = 40.0;         // mean shadow radius
  double darkness = 0.6;        // 1 - brightness in full shadow
  double wind_mps = 5.0;        // drift speed of the shadows
  double wind_from_deg = 270.0; // where the wind blows from, clockwise from north (meteorological)
};
CloudShadowSettings parse_cloud_shadows(const ConfigNode& node);  // {cover, size_m, darkness, wind_mps, wind_from_deg}

class CloudShadows {
 public:
  // Discs drawn over `area` (ENU metres) widened by the shadows' size and by the drift over
  // `duration_s`, so that the area stays covered at the same density the whole flight.
  CloudShadows(const CloudShadowSettings& settings, const Eigen::AlignedBox2d& area, double duration_s, std::uint64_t seed);
  // Brightness factor at ground position `xy` (ENU) at time `t_s` after the first image: 1 in
  // the sun, 1 - darkness in full shadow.
  double factor(const Eigen::Vector2d& xy, double t_s) const;
  Eigen::Vector2d velocity() const { return velocity_; }
  std::size_t clouds() const { return centres_.size(); }

 private:
  CloudShadowSettings s_;
  Eigen::Vector2d velocity_ = Eigen::Vector2d::Zero();
  std::vector<Eigen::Vector2d> centres_;
  std::vector<double> radii_;
};

// The brightness factor of every pixel of an image taken from `pose` at time `t_s`: each pixel's
// ray is cast onto the true ground (on a grid every `step_px` pixels, bilinearly interpolated;
// rays that miss it are sunlit). CV_32F, the camera's size.
cv::Mat illumination_field(const CloudShadows& clouds, const Camera& camera, const Pose& pose, double t_s, const RayCaster& ground,
                           int step_px = 8);

}  // namespace pitlab::sim
