// From rendered pinhole images to what a real camera delivers: post-render sensor effects
// (OpenCV) and JPEG files with EXIF (libexiv2), so that any photogrammetry package can take them.
#pragma once

#include <filesystem>
#include <string>

#include <opencv2/core.hpp>

#include "pitlab/core/camera.hpp"
#include "pitlab/core/config.hpp"
#include "pitlab/core/frame.hpp"

namespace pitlab::sim {

// Effects, applied in this order to the ideal render:
//   lens distortion   resampled so that a world point lands where the Brown-Conrady model of the
//                     camera (core/camera.hpp) puts it: reconstruction must then self-calibrate
//   motion blur       a box kernel of speed x exposure / GSD pixels along the image's vertical
//                     axis (the flight direction for a nadir camera with its top forward)
//   vignetting        brightness x (1 - strength r^2), r = distance from the centre / half diagonal
//   sensor noise      additive Gaussian, sigma in 8-bit grey levels, seeded per image
struct EffectOptions {
  bool distortion = false;
  double motion_blur_px = 0.0;      // computed from speed, exposure and GSD by the caller
  double vignetting = 0.0;          // 0..1
  double noise_sigma = 0.0;         // grey levels
};
struct EffectSettings {
  bool distortion = false;
  double exposure_s = 0.0;          // 0 = no motion blur
  double vignetting = 0.0;
  double noise_sigma = 0.0;
  int jpeg_quality = 95;
};
EffectSettings parse_effects(const ConfigNode& node);  // {distortion, exposure_s, vignetting, noise_sigma, jpeg_quality}

cv::Mat apply_effects(const cv::Mat& ideal, const Camera& camera, const EffectOptions& options, std::uint64_t seed);

// EXIF written into each JPEG.
struct ExifInfo {
  std::string make, model;
  double focal_mm = 0.0;
  Geodetic gps;                    // WGS84 latitude, longitude; altitude = ellipsoidal height here
  std::string datetime;            // "YYYY:MM:DD HH:MM:SS"
};
// Encodes `image` as JPEG with the EXIF, written atomically. Throws pitlab::Error on failure.
void write_jpeg(const std::filesystem::path& path, const cv::Mat& image, const ExifInfo& exif, int quality);

}  // namespace pitlab::sim
