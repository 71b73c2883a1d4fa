// Camera: pinhole intrinsics with Brown-Conrady distortion (Brown 1971; the OpenCV parameterisation
// k1 k2 k3 radial, p1 p2 tangential, as in cv::projectPoints).
//
// Conventions (OpenCV's): camera axes x right, y down, z forward (viewing direction); pixel
// coordinates have the centre of the top-left pixel at (0, 0), so an image of width W spans
// [-0.5, W - 0.5] and a centred principal point is cx = (W - 1) / 2. Renderers that sample pixel
// centres at (i + 0.5, j + 0.5) (POV-Ray) differ from this by half a pixel: convert at the boundary.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>

namespace pitlab {

struct Distortion {
  double k1 = 0.0, k2 = 0.0, k3 = 0.0;  // radial
  double p1 = 0.0, p2 = 0.0;            // tangential (decentering)
  bool is_zero() const { return k1 == 0 && k2 == 0 && k3 == 0 && p1 == 0 && p2 == 0; }
};

struct Camera {
  std::string model;  // free text, e.g. "Canon PowerShot S100"
  int width_px = 0;
  int height_px = 0;
  double fx_px = 0.0;  // focal length in pixels (focal_mm / pixel_pitch_mm)
  double fy_px = 0.0;
  double cx_px = 0.0;  // principal point, OpenCV pixel convention (see above)
  double cy_px = 0.0;
  Distortion distortion;

  // Distorted normalised coordinates of undistorted normalised coordinates (x/z, y/z).
  Eigen::Vector2d distort(const Eigen::Vector2d& xn) const;
  // Inverse of distort() by fixed-point iteration; converges for the moderate distortion of survey
  // cameras (|displacement| well below the radius). Returns nullopt if it does not converge.
  std::optional<Eigen::Vector2d> undistort(const Eigen::Vector2d& xd) const;
  // Pixel of a point in camera coordinates; nullopt behind the camera (z <= 0).
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& point_in_cam) const;
  // Unit ray direction in camera coordinates through a pixel (undistorting it first).
  std::optional<Eigen::Vector3d> ray(const Eigen::Vector2d& pixel) const;
  bool in_image(const Eigen::Vector2d& px) const {
    return px.x() >= -0.5 && px.y() >= -0.5 && px.x() < width_px - 0.5 && px.y() < height_px - 0.5;
  }
  // Empty string when valid, else the first problem ("fx_px must be > 0").
  std::string problem() const;
};

// A camera calibrated in pixels, as Metashape, OpenCV or COLMAP report it (a camera YAML of its
// own, `pitlab reconstruct --camera FILE`):
//   model: "FC6310S calibrated"        # optional
//   width_px: 5472
//   height_px: 3648
//   fx_px: 3666.7
//   fy_px: 3666.7                      # optional: fx_px
//   cx_px: 2735.9                      # optional: the image centre
//   cy_px: 1822.4
//   pixel_origin: pixel_centre         # or pixel_corner: (0, 0) is the first pixel's top-left
//                                      # corner (COLMAP, Pix4D; the centre then is W / 2), not its centre
//                                      # (OpenCV, pitlab: (W - 1) / 2); image_centre: cx, cy are offsets
//                                      # from the image's centre (Metashape's cx, cy)
//   distortion: {k1: 0, k2: 0, k3: 0, p1: 0, p2: 0}   # OpenCV's Brown-Conrady, normalised coordinates
// Converted to pitlab's convention (pixel centres at whole coordinates). Throws InputError naming
// file:line:column and key.
class ConfigNode;
Camera parse_calibrated_camera(const ConfigNode& node);
// The same camera for images `width` x `height` px (the calibration's resolution scaled: the
// focal length and the principal point scale with the image, pixel centres kept aligned); the
// aspect ratio must agree within half a pixel, else InputError.
Camera scaled_to(const Camera& c, int width, int height);

}  // namespace pitlab
