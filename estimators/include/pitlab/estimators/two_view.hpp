// Two-view geometry: the relative pose of a calibrated image pair from its verified matches, and
// triangulation with the checks incremental structure from motion applies to every new point
// (Hartley & Zisserman, Multiple View Geometry, 2nd ed., ch. 9 and 12).
//
// Poses follow core/pose.hpp; the pair's frame is camera a's (a at the origin looking along +z),
// the baseline scaled to unit length (the scale of a two-view model is arbitrary).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "pitlab/core/camera.hpp"
#include "pitlab/core/pose.hpp"
#include "pitlab/estimators/features.hpp"

namespace pitlab::estimators {

struct TriangulationChecks {
  double min_angle_deg = 2.0;       // intersection angle of the two rays (seed 003: keyframes at >= 3)
  double max_reprojection_px = 4.0; // in both images
};

// A point from two views (linear DLT of Hartley & Zisserman 12.2 through OpenCV), kept only in
// front of both cameras, with the rays meeting at >= min_angle_deg and reprojecting within
// max_reprojection_px. Pixels are distorted (as measured); the camera's model undistorts them.
std::optional<Eigen::Vector3d> triangulate(const Camera& camera, const Pose& a, const Pose& b, const Eigen::Vector2d& xa,
                                           const Eigen::Vector2d& xb, const TriangulationChecks& checks = {});

struct TwoViewModel {
  Pose a, b;                                   // a = identity, |b.centre| = 1
  std::vector<Eigen::Vector3d> points;         // one per kept match
  std::vector<std::pair<int, int>> matches;    // the matches the points come from
  double median_angle_deg = 0.0;               // intersection angle: a good initial pair has a wide one
};

// Decomposes the pair's essential matrix (cv::recoverPose: the one of four solutions with the points
// in front of both cameras) and triangulates the matches. Returns nullopt when the pair has no
// essential matrix or fewer than `min_points` points pass the checks.
std::optional<TwoViewModel> two_view_model(const Camera& camera, const Features& fa, const Features& fb, const PairMatches& pair,
                                           const TriangulationChecks& checks = {}, int min_points = 30);

}  // namespace pitlab::estimators
