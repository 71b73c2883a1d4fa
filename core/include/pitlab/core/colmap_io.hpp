// Reader of COLMAP's text model (cameras.txt, images.txt, points3D.txt; colmap.github.io, "Output
// format"), so that a reconstruction made by COLMAP can be judged against the same truth as
// pitlab's own (estimators/model_io.hpp writes the same format).
//
// Conventions converted on reading: COLMAP puts the centre of the top-left pixel at (0.5, 0.5),
// pitlab (core/camera.hpp) at (0, 0), so principal points and 2D points are shifted by -0.5 px;
// COLMAP's pose (QW QX QY QZ, TX TY TZ) is camera-from-world, pitlab's Pose world-from-camera.
// Camera models read: SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV, FULL_OPENCV (its
// k4-k6 must be zero: core/camera.hpp has no rational model).
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "pitlab/core/camera.hpp"
#include "pitlab/core/pose.hpp"

namespace pitlab {

struct ColmapImage {
  int id = 0, camera_id = 0;
  std::string name;
  Pose pose;
  int points2d = 0, triangulated = 0;  // 2D points listed, and those with a 3D point
  std::vector<Eigen::Vector2d> xy;      // the 2D points (pitlab pixel convention)
  std::vector<long> point3d_ids;        // their 3D point ids, -1 where none
};

struct ColmapPoint {
  long id = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double error_px = 0.0;  // COLMAP's mean reprojection error of the point
  int track_length = 0;
};

struct ColmapModel {
  std::map<int, Camera> cameras;
  std::vector<ColmapImage> images;
  std::vector<ColmapPoint> points;
};

// `dir` holds the three files (points3D.txt may be absent: no points). Throws InputError naming
// the file and line of a malformed entry or an unsupported camera model.
ColmapModel read_colmap_text(const std::filesystem::path& dir);

}  // namespace pitlab
