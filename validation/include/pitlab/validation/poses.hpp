// Camera pose accuracy: estimated camera poses against the true poses of a simulated flight, by
// image name. Two comparisons:
//   None        in the common frame as they stand (a georeferenced model against the truth: the
//               absolute accuracy of direct georeferencing);
//   Similarity  after the least-squares similarity (Umeyama 1991, Eigen::umeyama) from the
//               estimated onto the true camera centres: what remains is the block's shape error,
//               the measure for a model in an arbitrary frame and scale.
// Centre errors are estimate (aligned) - truth in the truth's frame (metres; ENU for pitlab's
// flights: x east, y north, z up); rotation error is the angle of R_true^T R_aligned (degrees).
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "pitlab/core/pose.hpp"
#include "pitlab/core/transform.hpp"

namespace pitlab::validation {

struct NamedPose {
  std::string name;
  Pose pose;
};

// Reads the poses of a pitlab.reconstruction (registered images only) or a pitlab.true_poses
// JSON file, or of a COLMAP text model when `path` is a folder (core/colmap_io.hpp). Throws
// InputError naming the file and the field.
std::vector<NamedPose> read_poses(const std::filesystem::path& path);

enum class PoseAlignment { None, Similarity };

struct PoseError {
  std::string name;
  Eigen::Vector3d centre_m = Eigen::Vector3d::Zero();
  double rotation_deg = 0.0;
};

struct PoseAccuracy {
  PoseAlignment alignment = PoseAlignment::None;
  Similarity3 truth_from_estimate;       // identity for None
  int compared = 0;
  std::vector<std::string> missing;      // true images the estimate lacks
  std::vector<PoseError> errors;
  double centre_rmse_m = 0.0, centre_rmse_h_m = 0.0, centre_rmse_v_m = 0.0, rotation_rmse_deg = 0.0;
  // False when a similarity is fitted to collinear centres (one strip, e.g. a video path): the
  // rotation about the line is then arbitrary, and so are the rotation errors (NaN).
  bool rotation_determined = true;
};

// Throws InputError when fewer than 3 images are common to both (2 for None).
PoseAccuracy pose_accuracy(const std::vector<NamedPose>& estimated, const std::vector<NamedPose>& truth, PoseAlignment alignment);

// The error of an estimated similarity dst = s R src + t against the true one, in the terms of
// the Helmert estimator's parameters (estimators/helmert.hpp: its rotation increment multiplies R
// from the left, its scale step is logarithmic), so that each can be held against the sigma the
// estimator states: translation t_est - t_true (metres, dst frame); rotation the rotation vector
// of R_est R_true^T (arc seconds about the dst axes, position vector sense); scale
// ln(s_est / s_true) in parts per million.
struct SimilarityError {
  Eigen::Vector3d translation_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d rotation_arcsec = Eigen::Vector3d::Zero();
  double scale_ppm = 0.0;
};
SimilarityError similarity_error(const Similarity3& estimate, const Similarity3& truth);

}  // namespace pitlab::validation
