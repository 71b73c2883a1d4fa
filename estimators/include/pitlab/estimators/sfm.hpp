// Incremental structure from motion (the COLMAP-style loop of Schonberger & Frahm, CVPR 2016, in
// its simplest form): an initial pair with a wide intersection angle, then image by image the one
// that sees most reconstructed points is registered by PnP-RANSAC, new tracks are triangulated
// with the angle and reprojection checks, and bundle adjustment (bundle.hpp) runs every few
// images and at the end, followed by removal of observations that reproject worse than a threshold.
// One calibrated camera for all images; the model's frame is the first image's, its scale the
// initial baseline (georeferencing comes after, or from priors in a later version).
#pragma once

#include <optional>
#include <vector>

#include "pitlab/estimators/bundle.hpp"
#include "pitlab/estimators/features.hpp"
#include "pitlab/estimators/two_view.hpp"

namespace pitlab::estimators {

struct SfmOptions {
  TriangulationChecks checks;
  double min_init_angle_deg = 4.0;
  int min_pnp_inliers = 25;
  double pnp_px = 4.0;
  int bundle_every = 4;           // registrations between bundle adjustments
  double max_reprojection_px = 4.0;  // observations beyond this after adjustment are dropped
  BundleOptions bundle;
};

struct SfmResult {
  std::vector<std::optional<Pose>> poses;     // per image; empty where not registered
  std::vector<Eigen::Vector3d> points;
  std::vector<int> point_track;               // the track each point comes from
  std::vector<Observation2D> observations;    // of the points, in the images that see them
  std::vector<int> order;                     // registration order
  double reprojection_rmse_px = 0.0;
  int registered() const;
};

SfmResult incremental_sfm(const Camera& camera, const std::vector<Features>& features, const std::vector<PairMatches>& pairs,
                          const std::vector<Track>& tracks, const SfmOptions& options = {});

}  // namespace pitlab::estimators
