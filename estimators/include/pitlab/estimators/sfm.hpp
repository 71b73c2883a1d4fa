// Incremental structure from motion (the COLMAP-style loop of Schonberger & Frahm, "Structure-from-
// Motion Revisited", CVPR 2016, in its plain form): an initial pair with a wide intersection angle,
// then image by image the one that sees most reconstructed points is registered by PnP-RANSAC, new
// tracks are triangulated with the angle and reprojection checks, and every few images bundle
// adjustment (bundle.hpp) runs, followed by removal of observations that reproject worse than a
// threshold and re-triangulation of the tracks that have no point yet (or lost it).
//
// Frame. Without priors the model's frame is the initial pair's first camera and its scale the
// initial baseline. With camera-centre priors (GNSS), as soon as the registered images with priors
// span a plane (not one line: a line leaves the roll about it free) the model is moved onto them by
// a 7-parameter similarity (helmert.hpp, with Baarda snooping of blunders) and from then on the
// bundle adjustment holds the frame by the priors instead of fixed poses: the result is in the
// priors' frame (e.g. local ENU metres), "direct georeferencing" as an RTK survey does it.
// One calibrated camera for all images.
#pragma once

#include <optional>
#include <vector>

#include "pitlab/core/progress.hpp"
#include "pitlab/estimators/bundle.hpp"
#include "pitlab/estimators/features.hpp"
#include "pitlab/estimators/two_view.hpp"

namespace pitlab::estimators {

struct SfmOptions {
  TriangulationChecks checks;
  double min_init_angle_deg = 4.0;
  int min_pnp_inliers = 25;
  double pnp_px = 4.0;
  // The PnP threshold when the bundle refines the radial distortion: the lens it starts from is
  // wrong by up to 14 px at the corners (a Phantom-class k1 -0.12 from zero at 547 px), so with
  // 4 px only the images' centres verify and no third image registers. COLMAP's absolute-pose
  // threshold is 12 px (abs_pose_max_error) for the same reason; the adjustments after it drop
  // observations beyond max_reprojection_px as before.
  double pnp_px_self_calibrating = 12.0;
  int bundle_every = 4;              // registrations between bundle adjustments
  double max_reprojection_px = 4.0;  // observations beyond this after an adjustment are dropped
  BundleOptions bundle;
  ProgressStyle progress = ProgressStyle::Silent;
};

struct SfmResult {
  Camera camera;                              // as refined (equal to the input without self-calibration)
  std::vector<std::optional<Pose>> poses;     // per image; empty where not registered
  std::vector<Eigen::Vector3d> points;
  std::vector<int> point_track;               // the track each point comes from
  std::vector<Observation2D> observations;    // of the points, in the images that see them
  std::vector<int> order;                     // registration order
  bool georeferenced = false;                 // in the priors' frame (see above)
  int bundle_adjustments = 0, bundle_iterations = 0;
  double reprojection_rmse_px = 0.0;
  int registered() const;
  // Per image: reprojection RMSE of its observations (NaN where none) and their count.
  std::vector<double> image_rmse_px() const;
  std::vector<int> image_observations() const;
  // Per point: its track length (the images that observe it).
  std::vector<int> track_lengths() const;
};

// `priors` are optional camera-centre priors (image indices as in `features`).
SfmResult incremental_sfm(const Camera& camera, const std::vector<Features>& features, const std::vector<PairMatches>& pairs,
                          const std::vector<Track>& tracks, const SfmOptions& options = {},
                          const std::vector<CentrePrior>& priors = {});

}  // namespace pitlab::estimators
