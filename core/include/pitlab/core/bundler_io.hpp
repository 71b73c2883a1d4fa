// Reader of Bundler's camera solution, `bundle.out` (format v0.3, Snavely et al. 2006, "Photo
// tourism", SIGGRAPH; the Bundler user's manual, "Output format"), with its image list
// (`list.txt`, one image per line, the camera's index its line's). Metashape, Pix4D,
// RealityCapture, OpenMVG and COLMAP export it, so that their camera solutions can be judged
// against pitlab's truth.
//
// Bundler's conventions, converted by `pose_of` and `pixel_of`: a camera looks down its -z axis
// with y up (pitlab: +z forward, y down); a camera is P = R X + t (camera from world); a point's
// image position is (x, y) from the image's centre, x right, y up, where p = -P / P_z and
// (x, y) = f (1 + k1 |p|^2 + k2 |p|^4) p: k1, k2 act on the normalised coordinates as OpenCV's
// do (core/camera.hpp). The centre is the image's geometric centre, pitlab's ((w - 1) / 2,
// (h - 1) / 2) with the top-left pixel's centre at (0, 0). A camera Bundler did not
// reconstruct is written as all zeros (f = 0).
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "pitlab/core/camera.hpp"
#include "pitlab/core/pose.hpp"
#include "pitlab/core/point_cloud.hpp"

namespace pitlab {

struct BundlerCamera {
  double f = 0.0, k1 = 0.0, k2 = 0.0;                  // focal length (pixels), radial distortion
  Eigen::Matrix3d R = Eigen::Matrix3d::Zero();          // Bundler camera from world (rows)
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  bool registered() const { return f != 0.0; }
};

struct BundlerView {
  int camera = 0, key = 0;  // camera index (0-based, list.txt's line), the feature's index in its image
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();  // Bundler's image position: from the centre, y up
};

struct BundlerPoint {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Rgb8 colour;
  std::vector<BundlerView> views;
};

struct BundlerModel {
  std::vector<std::string> names;  // list.txt's file names (the folders dropped), one per camera
  std::vector<BundlerCamera> cameras;
  std::vector<BundlerPoint> points;
};

// Throws InputError naming the file and line: a header other than "# Bundle file v0.3", counts
// that the file does not hold, a non-finite or malformed number, a rotation that is not one
// (R R^T within 1e-4 of I, det +1), a view naming a camera the file lacks or one not
// reconstructed, a list whose lines are not one per camera, a repeated image name.
BundlerModel read_bundler(const std::filesystem::path& bundle_out, const std::filesystem::path& list_txt);

// A reconstructed camera's pose in pitlab's convention (world_from_cam, centre).
Pose pose_of(const BundlerCamera& c);
// pitlab's pixel (OpenCV convention) of a Bundler image position in an image of w x h pixels.
Eigen::Vector2d pixel_of(const Eigen::Vector2d& xy, int width_px, int height_px);
// pitlab's camera for Bundler's f, k1, k2 in an image of w x h pixels: principal point at the centre.
Camera camera_of(const BundlerCamera& c, int width_px, int height_px);

}  // namespace pitlab
