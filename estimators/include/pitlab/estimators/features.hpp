// Image features and their matching: the first stages of structure from motion (seed 001: SIFT
// keypoints, an approximate-nearest-neighbour k-d tree, Lowe's ratio test r < 0.6, RANSAC on the
// epipolar geometry; seed 003: fundamental-matrix RANSAC with a 3 px threshold).
//
// Pixel coordinates follow core/camera.hpp (OpenCV): the centre of the top-left pixel is (0, 0).
#pragma once

#include <opencv2/core.hpp>

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "pitlab/core/camera.hpp"

namespace pitlab::estimators {

enum class FeatureType { Sift, Orb, Akaze };

struct FeatureOptions {
  FeatureType type = FeatureType::Sift;
  int max_features = 4000;  // per image
  int grid = 4;             // grid x grid cells share the budget, so features cover the image
};

struct Features {
  std::vector<Eigen::Vector2f> xy;  // keypoint positions, pixels
  std::vector<float> size, response;
  cv::Mat descriptors;              // one row per keypoint: CV_32F (SIFT) or CV_8U (ORB, AKAZE)
  int width_px = 0, height_px = 0;  // of the image they come from
};

// Detects and describes features in a grey or colour image. Keypoints are detected up to three
// times the budget, then the strongest are kept per grid cell (the budget split evenly), and any
// budget a sparse cell leaves is given to the strongest remaining keypoints.
Features detect_features(const cv::Mat& image, const FeatureOptions& options = {});

// The same for an image file, through a cache: `cache_dir/<hash>.feat`, the hash covering the
// file's bytes and the options (no cache when cache_dir is empty). Throws InputError naming the
// file when it cannot be read or has no features.
Features image_features(const std::filesystem::path& image, const FeatureOptions& options,
                        const std::filesystem::path& cache_dir);

// Candidate image pairs (i < j).
std::vector<std::pair<int, int>> exhaustive_pairs(int images);
// Pairs whose approximate camera positions (e.g. GNSS) are closer than max_distance_m
// horizontally: for a flight, the footprint size; cost grows linearly with the flight, not
// quadratically.
std::vector<std::pair<int, int>> nearby_pairs(const std::vector<Eigen::Vector3d>& positions, double max_distance_m);
// Each frame with the next `window` frames (video).
std::vector<std::pair<int, int>> sequential_pairs(int images, int window);

struct MatchOptions {
  double ratio = 0.6;        // Lowe's ratio test (seed 001)
  bool mutual = true;        // keep only matches that are each other's best
  double ransac_px = 3.0;    // epipolar distance threshold (seed 003)
  double confidence = 0.999;
  int min_inliers = 15;
};

struct PairMatches {
  int i = 0, j = 0;
  std::vector<std::pair<int, int>> matches;  // (feature in i, feature in j), geometrically verified
  int putative = 0;                           // before verification
  Eigen::Matrix3d model = Eigen::Matrix3d::Zero();  // E (known intrinsics) or F
  bool essential = false;
};

// Descriptor matching (FLANN k-d trees for SIFT, LSH for binary descriptors) with the ratio test
// and the mutual check, then RANSAC on the essential matrix when `camera` is given (points
// undistorted first) or on the fundamental matrix (8-point) otherwise. Pairs with fewer than
// min_inliers verified matches come back with no matches.
PairMatches match_pair(const Features& a, const Features& b, const MatchOptions& options, const std::optional<Camera>& camera,
                       int i = 0, int j = 1);

// The geometric verification step of match_pair alone, on putative matches from elsewhere.
PairMatches verify_matches(const Features& a, const Features& b, std::vector<std::pair<int, int>> putative,
                           const MatchOptions& options, const std::optional<Camera>& camera, int i = 0, int j = 1);

// Tracks by union-find over the verified matches: each track lists (image, feature) observations;
// tracks that would hold two features of one image are dropped (inconsistent), as are tracks
// shorter than min_length.
using Track = std::vector<std::pair<int, int>>;
std::vector<Track> build_tracks(const std::vector<PairMatches>& pairs, const std::vector<int>& features_per_image,
                                int min_length = 2);

}  // namespace pitlab::estimators
