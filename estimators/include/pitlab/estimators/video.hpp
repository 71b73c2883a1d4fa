// Video: feature tracking frame to frame and keyframe selection, seed 003's method (Wiens et al.):
// Harris corners tracked by pyramidal Kanade-Lucas-Tomasi optical flow (Shi & Tomasi 1994; OpenCV's
// calcOpticalFlowPyrLK, 21 x 21 px window, 4 pyramid levels each half the resolution), a frame kept
// as a keyframe once the mean triangulation angle of its tracks with the previous keyframe reaches
// 3 degrees (here the median angle), the correspondences between keyframes verified by fundamental-matrix RANSAC with a
// 3 px threshold, and only tracks seen in >= 3 keyframes used.
//
// Triangulation angle without poses: the relative rotation R of the two frames from their
// essential matrix (known intrinsics, cv::recoverPose), then per track the angle between the ray
// in the keyframe and the rotated ray in the new frame; a pure rotation (panning) gives 0.
// Lost tracks are dropped by a forward-backward check (track back from the new frame; a point that
// does not return within 0.5 px is unreliable: Kalal et al., ICPR 2010); new corners are detected
// in each keyframe away from the surviving ones, so tracks keep covering the image.
#pragma once

#include <filesystem>
#include <vector>

#include "pitlab/core/camera.hpp"
#include "pitlab/core/progress.hpp"
#include "pitlab/estimators/features.hpp"

namespace pitlab::estimators {

struct KltOptions {
  int max_corners = 2000;
  double corner_quality = 0.01;      // of the strongest Harris response (cv::goodFeaturesToTrack)
  double min_corner_distance_px = 8.0;
  int window_px = 21;                // seed 003's patch
  int pyramid_levels = 4;            // including the full resolution
  double max_forward_backward_px = 0.5;
  double min_keyframe_angle_deg = 3.0;
  double ransac_px = 3.0;            // epipolar distance of the fundamental-matrix RANSAC
  // The relative rotation for the angle needs a tighter threshold: at a few degrees of parallax a
  // loose one lets the essential matrix trade rotation for translation (KLT is good to ~0.2 px).
  double angle_ransac_px = 0.5;
  ProgressStyle progress = ProgressStyle::Silent;
};

struct VideoTracks {
  std::vector<int> keyframes;           // indices into the frames
  std::vector<double> keyframe_angle_deg;  // mean triangulation angle with the previous keyframe (0 for the first)
  std::vector<Features> features;       // per keyframe: the tracked points (no descriptors)
  // Consecutive keyframes (indices into `keyframes`), verified, then keyframes two apart (k, k + 2)
  // linked through the middle one (all consecutive pairs come first).
  std::vector<PairMatches> pairs;
};

// Tracks the frames (in time order). Throws InputError when a frame cannot be read, differs in
// size from the camera, or has no corners to track.
VideoTracks track_video(const std::vector<std::filesystem::path>& frames, const Camera& camera, const KltOptions& options = {});

}  // namespace pitlab::estimators
