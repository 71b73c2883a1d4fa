// Multi-view PatchMatch stereo with slanted support planes for one reference image (internal to
// estimators/, used by dense.cpp). Each pixel carries a plane hypothesis (depth along the optical
// axis and a unit normal, in the reference camera's frame); its cost is 1 - NCC between the
// reference's window and the window that the plane's homography maps into each source view,
// aggregated over the best half of the sources (occlusion: a source that does not see the point
// should not veto it). Hypotheses spread by red-black checkerboard propagation from the four
// neighbours and are refined by random perturbations of shrinking size (Bleyer et al. 2011, BMVC;
// Galliani et al. 2015, ICCV "Gipuma"; Schoenberger et al. 2016, ECCV, for the homography and the
// multi-view cost). Because a plane's homography follows the surface's slant, steep faces (a
// pit's benches) are matched without the fronto-parallel bias of block matching, and depths are
// continuous (no sub-pixel locking of a disparity fit).
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace pitlab::estimators::detail {

// A source image, undistorted onto the same pinhole as the reference (f, cx, cy), grey as CV_32F.
struct PmSource {
  cv::Mat gray;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // source camera from reference camera: X_s = R X_r + t
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
};

struct PmOptions {
  double min_depth = 1.0, max_depth = 100.0;  // search range along the optical axis (model units)
  int window_radius = 4;                      // window of (2 r + 1)^2 pixels ...
  int window_step = 2;                        // ... sampled every `step` pixels (25 samples at 4 and 2)
  int iterations = 6;                         // red and black half-sweeps each
  int stride = 2;                             // a depth for every stride-th pixel in x and y (windows keep full resolution)
  double min_texture_sd = 1.0;                // reference windows flatter than this (grey levels) are not matched
  double max_cost = 0.5;                      // 1 - NCC above this: no depth
  double bilateral_sigma = 0.0;               // > 0: NCC weighted by grey-level similarity (this sigma, grey levels) and distance (sigma r)
  std::uint64_t seed = 1;
};

// Maps of (width / stride) x (height / stride): map pixel (i, j) is image pixel (stride i, stride j).
struct PmResult {
  cv::Mat depth;   // CV_32F, NaN where unmatched
  cv::Mat normal;  // CV_32FC3, unit normals in the reference camera frame (towards it)
  cv::Mat cost;    // CV_32F, aggregated 1 - NCC
};

// f, cx, cy: the common pinhole (pixels). Images of the reference's size.
PmResult patchmatch(const cv::Mat& reference_gray, const std::vector<PmSource>& sources, double f, double cx, double cy, const PmOptions& options);

}  // namespace pitlab::estimators::detail
