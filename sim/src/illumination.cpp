#include "pitlab/sim/illumination.hpp"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <numbers>
#include <random>

#include "pitlab/core/rng.hpp"

namespace pitlab::sim {

CloudShadowSettings parse_cloud_shadows(const ConfigNode& n) {
  CloudShadowSettings c;
  c.cover = n.get("cover", c.cover, Range::closed(0.0, 0.9));
  c.size_m = n.get("size_m", c.size_m, Range::positive());
  c.darkness = n.get("darkness", c.darkness, Range::closed(0.0, 1.0));
  c.wind_mps = n.get("wind_mps", c.wind_mps, Range::closed(0.0, 50.0));
  c.wind_from_deg = n.get("wind_from_deg", c.wind_from_deg, Range::closed(0.0, 360.0));
  n.finish();
  return c;
}

CloudShadows::CloudShadows(const CloudShadowSettings& s, const Eigen::AlignedBox2d& area, double duration_s, std::uint64_t seed) : s_(s) {
  // The wind blows from wind_from_deg, so the shadows move towards the opposite azimuth.
  const double to = (s.wind_from_deg + 180.0) * std::numbers::pi / 180.0;
  velocity_ = s.wind_mps * Eigen::Vector2d(std::sin(to), std::cos(to));
  if (s.cover <= 0) return;
  // Discs that can reach the area at any time of the flight: the area widened by the largest
  // radius and shifted back against the drift.
  const double rmax = 1.5 * s.size_m;
  Eigen::AlignedBox2d box(area.min() - Eigen::Vector2d::Constant(rmax), area.max() + Eigen::Vector2d::Constant(rmax));
  box.extend(box.min() - velocity_ * duration_s);
  box.extend(box.max() - velocity_ * duration_s);
  // E[r^2] for r uniform in [0.5, 1.5] size: (1.5^3 - 0.5^3) / 3 size^2 = 13/12 size^2.
  const double mean_r2 = 13.0 / 12.0 * s.size_m * s.size_m;
  const double lambda = -std::log(1.0 - s.cover) / (std::numbers::pi * mean_r2);
  Rng rng = make_rng(seed, "cloud shadows");
  std::poisson_distribution<int> count(lambda * box.volume());
  std::uniform_real_distribution<double> ux(box.min().x(), box.max().x()), uy(box.min().y(), box.max().y()), ur(0.5, 1.5);
  const int n = count(rng);
  for (int i = 0; i < n; ++i) {
    const double y = uy(rng), x = ux(rng);  // in this order: core/rng.hpp
    centres_.emplace_back(x, y);
    radii_.push_back(ur(rng) * s.size_m);
  }
}

double CloudShadows::factor(const Eigen::Vector2d& xy, double t_s) const {
  double shade = 0.0;
  const Eigen::Vector2d p = xy - velocity_ * t_s;  // the field's own coordinates
  for (std::size_t i = 0; i < centres_.size() && shade < 1.0; ++i) {
    const double r = radii_[i], w = 0.3 * r, d = (p - centres_[i]).norm();
    if (d >= r + w / 2) continue;
    const double u = std::clamp((r + w / 2 - d) / w, 0.0, 1.0);
    shade = std::max(shade, u * u * (3 - 2 * u));
  }
  return 1.0 - s_.darkness * shade;
}

cv::Mat illumination_field(const CloudShadows& clouds, const Camera& cam, const Pose& pose, double t_s, const RayCaster& ground, int step_px) {
  const int gw = (cam.width_px - 1) / step_px + 2, gh = (cam.height_px - 1) / step_px + 2;
  cv::Mat coarse(gh, gw, CV_32F);
  Camera pinhole = cam;
  pinhole.distortion = {};  // the field is applied to the ideal pinhole render
  for (int j = 0; j < gh; ++j)
    for (int i = 0; i < gw; ++i) {
      float f = 1.f;
      if (const auto ray = pinhole.ray({static_cast<double>(i * step_px), static_cast<double>(j * step_px)}))
        if (const auto hit = ground.first_hit(pose.centre, pose.world_from_cam * *ray))
          f = static_cast<float>(clouds.factor((pose.centre + hit->distance * (pose.world_from_cam * *ray)).head<2>(), t_s));
      coarse.at<float>(j, i) = f;
    }
  // Grid node (i, j) sits at pixel (i step, j step): an affine warp puts it there exactly.
  cv::Mat out;
  const cv::Mat m = (cv::Mat_<double>(2, 3) << step_px, 0, 0, 0, step_px, 0);
  cv::warpAffine(coarse, out, m, cv::Size(cam.width_px, cam.height_px), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  return out;
}

}  // namespace pitlab::sim
