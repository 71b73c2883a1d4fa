// The sparse reconstruction of a set of images, stage by stage: features (cached per image), pair
// selection, matching with geometric verification, tracks, incremental SfM with bundle adjustment,
// repeated on the images left over so that a block that breaks apart is reported as components
// rather than silently cut to its largest part. Runs on any image set (real or simulated): the
// inputs are image files, one camera's intrinsics and optional approximate camera positions.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "pitlab/core/frame.hpp"
#include "pitlab/core/progress.hpp"
#include "pitlab/core/transform.hpp"
#include "pitlab/estimators/features.hpp"
#include "pitlab/estimators/sfm.hpp"
#include "pitlab/estimators/video.hpp"

namespace pitlab::estimators {

struct ImageInput {
  std::filesystem::path path;
  std::string name;                         // as listed (e.g. the file name)
  std::optional<Eigen::Vector3d> position;  // approximate camera centre (GNSS), metres, in `positions_frame`
};

// Auto: footprint pairs when every image has a position and the ground height is known,
// nearest-neighbour pairs when only the positions are, else exhaustive.
enum class PairMode { Auto, Exhaustive, Footprint, Nearest, Sequential };

struct ReconstructionOptions {
  FeatureOptions features;
  MatchOptions matching;
  PairMode pairs = PairMode::Auto;
  std::optional<double> ground_height_m;  // Footprint: mean ground height in the positions' frame
  int nearest = 20;               // Nearest: each image with its k nearest by position (COLMAP's spatial matcher)
  double max_pair_distance_m = 0; // Nearest: also within this horizontal distance (0 = no limit)
  int sequential_window = 5;      // Sequential: each frame with the next few (video, seed 003)
  SfmOptions sfm;
  bool position_priors = true;    // positions as camera-centre priors (sfm.hpp), when every image has one
  Eigen::Vector3d prior_sigma_m = Eigen::Vector3d(0.05, 0.05, 0.10);  // of the positions (RTK-class default)
  int min_component_images = 3;   // smaller leftover groups are not reported as components
  std::filesystem::path cache_dir;  // feature cache; empty: no cache
  ProgressStyle progress = ProgressStyle::Auto;
};

struct StageTimes {
  double features_s = 0, matching_s = 0, tracks_s = 0, sfm_s = 0;
};

struct Component {
  SfmResult model;
  std::vector<int> images;  // registered images, indices into Reconstruction::images
};

struct Reconstruction {
  std::vector<ImageInput> images;
  Frame positions_frame;             // of the positions, and of the model when it is georeferenced
  Camera camera;                     // the input intrinsics (the components hold the refined ones)
  std::vector<int> features;         // per image
  std::vector<Eigen::Vector2i> image_size;  // per image, pixels
  int candidate_pairs = 0, verified_pairs = 0, tracks = 0;
  std::vector<Component> components; // largest first; components[0] is "the" model
  std::vector<int> unregistered;     // images in no component
  StageTimes times;
  // The sigmas the positions entered the adjustment with (ReconstructionOptions::prior_sigma_m);
  // none when they did not (no positions, or position_priors off). Recorded so that a later
  // GCP-BA (pitlab georef) weighs the same positions the same way by default.
  std::optional<Eigen::Vector3d> prior_sigma_m;
};

// Throws InputError: fewer than 2 images, an unreadable image or one with no features (naming the
// file), an image whose size differs from the camera's (the intrinsics would not fit it).
Reconstruction reconstruct(const std::vector<ImageInput>& images, const Frame& positions_frame, const Camera& camera,
                           const ReconstructionOptions& options = {});

// The SfM stage alone, on features and verified pairs already made (rec.images, rec.camera,
// rec.features and rec.positions_frame filled): SfM on all images, then again on the images no
// model holds, with only the pairs among them, until no model starts; fills rec.components
// (largest first, each >= min_component_images apart from the first) and rec.unregistered.
void sfm_components(Reconstruction& rec, const std::vector<Features>& features, const std::vector<PairMatches>& verified,
                    const ReconstructionOptions& options, int min_track_length = 2);

// The same for a video (frames in time order): KLT tracking and keyframes (video.hpp) instead of
// descriptor matching; the reconstruction's images are the keyframes, tracks need >= 3 of them.
Reconstruction reconstruct_video(const std::vector<ImageInput>& frames, const Frame& positions_frame, const Camera& camera,
                                 const ReconstructionOptions& options = {}, const KltOptions& klt = {});

// Pairs whose predicted nadir footprints can overlap: each image's footprint on the plane at
// ground_height_m (camera height above it x the field of view) is bounded by a circle of its half
// diagonal, whatever the yaw; pairs whose circles overlap (a superset of the overlapping
// footprints that needs no attitude). The neighbourhood is bounded, so the cost grows linearly.
std::vector<std::pair<int, int>> footprint_pairs(const std::vector<Eigen::Vector3d>& positions, const Camera& camera, double ground_height_m);

// The similarity from the positions' frame into a component's model frame, fitted from its
// camera centres onto the images' positions (identity for a georeferenced model): how targets
// known in the GNSS frame are predicted in a free network. Throws InputError with fewer than 3
// positioned images or no positions frame.
Similarity3 model_from_positions(const Reconstruction& rec, const Component& component);

// Each image with its k nearest neighbours by horizontal position, closer than max_distance_m
// when it is > 0; pairs (i < j), each once.
std::vector<std::pair<int, int>> nearest_pairs(const std::vector<Eigen::Vector3d>& positions, int k, double max_distance_m = 0.0);

}  // namespace pitlab::estimators
