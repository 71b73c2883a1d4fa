// Reader of Agisoft Metashape's camera export ("Agisoft XML": File > Export > Export Cameras;
// Agisoft Metashape User Manual, Appendix C "Camera models"), so that Metashape's alignment is
// judged against pitlab's truth.
//
// What is read, from the document's first chunk: sensors of type "frame" with their calibration
// (the "adjusted" one where there are two: f, cx, cy, b1, b2, k1-k4, p1, p2, and its resolution),
// the cameras (sensor, label, the 4 x 4 transform of camera to chunk coordinates; cameras without a
// transform were not aligned), cameras inside groups too, the chunk's transform (rotation,
// translation, scale: chunk to world, geocentric where the chunk is georeferenced), the markers
// (label, reference x y z) and their projections (per camera, x y in pixels).
//
// Metashape's conventions, converted by `camera_of`, `pose_of` and `pixel_of`: image coordinates
// with the top-left corner of the image at (0, 0) (pitlab: that pixel's centre), x right, y down;
// the frame camera's projection u = w / 2 + cx + x' (f + b1) + y' b2, v = h / 2 + cy + y' f, where
// (x', y') are x = X / Z, y = Y / Z distorted by K1-K4 radially and by P1, P2 tangentially with
// x' = x (1 + K1 r^2 + ...) + P1 (r^2 + 2 x^2) + 2 P2 x y (Metashape's P1 is OpenCV's p2 and its
// P2 OpenCV's p1). Camera axes x right, y down, z forward, as pitlab's.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "pitlab/core/camera.hpp"
#include "pitlab/core/pose.hpp"

namespace pitlab {

struct MetashapeSensor {
  int id = 0;
  std::string label;
  int width = 0, height = 0;
  double f = 0, cx = 0, cy = 0, b1 = 0, b2 = 0, k1 = 0, k2 = 0, k3 = 0, k4 = 0, p1 = 0, p2 = 0;  // Metashape's names and meaning
};

struct MetashapeCamera {
  int id = 0, sensor_id = 0;
  std::string label;
  std::optional<Eigen::Matrix4d> transform;  // camera to chunk; none: not aligned
};

struct MetashapeMarker {
  int id = 0;
  std::string label;
  std::optional<Eigen::Vector3d> reference;          // as the file gives it (the chunk's reference CRS)
  std::vector<std::pair<int, Eigen::Vector2d>> projections;  // camera id, Metashape pixel (corner origin)
};

struct MetashapeModel {
  std::vector<MetashapeSensor> sensors;
  std::vector<MetashapeCamera> cameras;
  std::vector<MetashapeMarker> markers;
  // Chunk to world: X_world = scale R X_chunk + t (identity when the chunk has no transform).
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  double scale = 1.0;
  bool has_transform = false;  // the chunk has a <transform> (Metashape writes one once it is georeferenced)
  std::string reference;  // the chunk's reference CRS as written (WKT or a name), empty where none
};

// Throws InputError naming the file and the element: not XML, no chunk, a sensor that is not a
// frame camera or whose calibration lacks f, a skew (b2) or K4 pitlab's camera cannot hold, a
// transform that is not 16 finite numbers or not a rigid motion, a camera naming a missing sensor.
MetashapeModel read_metashape_xml(const std::filesystem::path& xml);

// An aligned camera's pose in the chunk's own coordinates (an arbitrary frame and scale, as a
// COLMAP model's; the chunk's transform to the world is kept in the model, not applied).
Pose pose_of(const MetashapeCamera& c);
Camera camera_of(const MetashapeSensor& s);
// pitlab's pixel (top-left pixel's centre at 0) of Metashape's image coordinates.
Eigen::Vector2d pixel_of_metashape(const Eigen::Vector2d& xy);

}  // namespace pitlab
