// Measurement of ground targets (GCPs and check points) in the images, the step a surveyor does
// by clicking targets in Metashape or ODM's GCP interface: each target is predicted in every
// image from the current poses, found near the prediction and refined to sub-pixel precision.
//
// Targets are 2 x 2 checkerboard discs (scenes/targets.hpp; the common "chequered" aerial
// target): the surveyed point is the checkerboard's centre, a saddle point of the image
// intensity. Detection: local minima of the determinant of the Hessian of the image smoothed at a
// third of the target's imaged radius, inside the search window (rotation invariant, so the
// target's yaw does not matter), strongest first; refinement: cv::cornerSubPix, whose
// gradient-orthogonality condition holds at a saddle as at a corner (Forstner & Gulch 1987).
// Rejection of false detections: the intensity on circles of half and 0.8 of the radius around the
// refined centre must be the square wave a checkerboard gives: most of its variance in the second
// angular harmonic (a square wave has 8 / pi^2 = 81 % there), little in the first, and enough
// contrast; of the candidates that pass with at least 0.8 of the best contrast, the nearest the
// prediction is the target (the window, cut to the image, may be wide).
// Pixels follow core/camera.hpp (centre of the top-left pixel at (0, 0)).
#pragma once

#include <opencv2/core.hpp>

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "pitlab/core/camera.hpp"
#include "pitlab/core/pose.hpp"

namespace pitlab::estimators {

struct TargetPoint {
  std::string id;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // in the poses' frame, metres
};

struct TargetOptions {
  double target_diameter_m = 1.0;
  double model_units_per_m = 1.0;   // scale of the poses' frame (a free network's is arbitrary)
  double min_radius_px = 4.0;       // targets imaged smaller cannot be measured reliably
  double search_fraction = 0.6;     // search window half-size as a fraction of the imaged radius
  // 1-sigma horizontal error of the predictions' frame (the camera positions': RTK a few cm, DGPS
  // half a metre), metres: the search window is at least 3 sigma, so that targets predicted from
  // DGPS-class positions are still found (a surveyor clicks them wherever they are).
  double position_sigma_m = 0.0;
  double min_harmonic_share = 0.5;  // of the circle profile's variance in the 2nd harmonic
  double max_first_harmonic_share = 0.25;
  double min_contrast = 25.0;       // grey levels (0-255) between the profile's quartiles
};

struct TargetObservation {
  std::string id;
  int image = 0;
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();      // measured
  Eigen::Vector2d predicted = Eigen::Vector2d::Zero();  // from the pose
  double harmonic_share = 0.0;                          // quality of the checkerboard profile
};

// Measures one target in one grey image (CV_8U) near `predicted`, imaged with radius `radius_px`.
std::optional<TargetObservation> measure_target(const cv::Mat& grey, const Eigen::Vector2d& predicted, double radius_px,
                                                const TargetOptions& options = {});

// All targets in all images with a pose (unregistered images are skipped). With position_sigma_m
// (a frame known to metres), in two passes: the first in the wide window, then, from the median
// ground offset of its detections (the block's shift) and their spread, again with every target
// moved by that shift in a window of 3 x the spread. Throws InputError when an image cannot be
// read.
std::vector<TargetObservation> measure_targets(const std::vector<std::filesystem::path>& images, const std::vector<std::optional<Pose>>& poses,
                                               const Camera& camera, const std::vector<TargetPoint>& targets,
                                               const TargetOptions& options = {});

}  // namespace pitlab::estimators
