// Reader of OpenSfM's camera solution (`reconstruction.json`, and optionally its `tracks.csv`;
// opensfm.org, "Dataset structure" and "Geometric models"), the engine of OpenDroneMap, so that
// its SfM can be judged against pitlab's truth.
//
// OpenSfM's conventions, converted by `pose_of`, `camera_of` and `pixel_of`: a shot's `rotation`
// is the axis-angle vector of R and `translation` t of x_cam = R X + t (camera axes x right,
// y down, z forward, as pitlab's); image coordinates are normalised, n = (u + 0.5 - w / 2) /
// max(w, h) with u pitlab's pixel (top-left pixel's centre 0), y down. Cameras: "perspective"
// (focal, k1, k2: radial on x / z, y / z, as OpenCV's) and "brown" (focal_x, focal_y, c_x, c_y,
// k1, k2, k3, p1, p2: OpenCV's full model in normalised units). The points are in a topocentric
// frame at `reference_lla` (latitude, longitude, altitude taken as height above the ellipsoid)
// where the file has one, else arbitrary.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "pitlab/core/camera.hpp"
#include "pitlab/core/frame.hpp"
#include "pitlab/core/point_cloud.hpp"
#include "pitlab/core/pose.hpp"

namespace pitlab {

struct OpenSfmCamera {
  std::string id, projection;  // projection: "perspective" or "brown"
  int width = 0, height = 0;
  double focal_x = 0, focal_y = 0, c_x = 0, c_y = 0;  // normalised by max(width, height); c from the centre
  double k1 = 0, k2 = 0, k3 = 0, p1 = 0, p2 = 0;
};

struct OpenSfmShot {
  std::string name, camera;
  Eigen::Vector3d rotation = Eigen::Vector3d::Zero();  // axis-angle (radians) of R, world to camera
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
};

struct OpenSfmPoint {
  std::string id;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Rgb8 colour;
};

struct OpenSfmObservation {
  std::string image, track;                    // the shot's name, the point's id
  Eigen::Vector2d normalised = Eigen::Vector2d::Zero();
};

struct OpenSfmModel {
  std::vector<OpenSfmCamera> cameras;
  std::vector<OpenSfmShot> shots;
  std::vector<OpenSfmPoint> points;
  std::vector<OpenSfmObservation> observations;  // from tracks.csv, those of the model's shots and points
  std::optional<Geodetic> reference;             // reference_lla
  std::size_t reconstructions = 0;               // in the file; the first (OpenSfM's largest) is read
};

// Throws InputError naming the file and the field or line: not a JSON list of reconstructions, a
// missing or non-numeric field, a projection other than perspective or brown, a shot naming a
// camera the file lacks, a rotation or translation that is not 3 finite numbers, a tracks line
// that is not tab-separated image, track, feature, x, y[, ...].
OpenSfmModel read_opensfm(const std::filesystem::path& reconstruction_json, const std::filesystem::path& tracks_csv = {});

Pose pose_of(const OpenSfmShot& shot);
Camera camera_of(const OpenSfmCamera& camera);
// pitlab's pixel of a normalised image position in the camera's image.
Eigen::Vector2d pixel_of(const OpenSfmCamera& camera, const Eigen::Vector2d& normalised);

}  // namespace pitlab
