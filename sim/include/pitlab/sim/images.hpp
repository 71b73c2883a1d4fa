// From rendered pinhole images to what a real camera delivers: post-render sensor effects
// (OpenCV) and JPEG files with EXIF (libexiv2), so that any photogrammetry package can take them.
#pragma once

#include <filesystem>
#include <string>

#include <opencv2/core.hpp>

#include "pitlab/core/camera.hpp"
#include "pitlab/core/config.hpp"
#include "pitlab/core/frame.hpp"
#include "pitlab/sim/illumination.hpp"

namespace pitlab::sim {

// Effects, applied in this order to the ideal render:
//   illumination      x a per-pixel brightness field (cloud shadows, illumination.hpp), on the
//                     scene's radiance, so before the lens
//   lens distortion   resampled so that a world point lands where the Brown-Conrady model of the
//                     camera (core/camera.hpp) puts it: reconstruction must then self-calibrate
//   rolling shutter   rows read out top to bottom over `readout_s` while the camera moves forward
//                     (towards the image top, as planned): row y is seen from a camera displaced
//                     v (y / H - 1/2) readout along the track, which moves the ground in it by
//                     s (y / H - 1/2) pixels down the image, s = v readout / GSD. The pose in
//                     truth/poses.json is the middle row's. First order: exact for ground at the
//                     GSD's distance, the parallax of nearer or farther ground scaled by its
//                     distance is not modelled (Vautherin et al. 2016, "Photogrammetric accuracy
//                     and modeling of rolling shutter cameras", ISPRS Annals III-3: readouts of
//                     consumer drone cameras of 30-75 ms)
//   motion blur       a box kernel of speed x exposure / GSD pixels along the image's vertical
//                     axis (the flight direction for a nadir camera with its top forward)
//   vignetting        brightness x (1 - strength r^2), r = distance from the centre / half diagonal
//   exposure gain     brightness x g, g = 1 + N(0, gain_sigma) per image (automatic exposure
//                     following the scene and the light), seeded per image
//   sensor noise      additive Gaussian, sigma in 8-bit grey levels, seeded per image
// and then JPEG compression at `jpeg_quality` (write_jpeg).
struct EffectOptions {
  bool distortion = false;
  double rolling_shutter_px = 0.0;  // s above: speed x readout / GSD, computed by the caller
  double motion_blur_px = 0.0;      // computed from speed, exposure and GSD by the caller
  double vignetting = 0.0;          // 0..1
  double gain = 1.0;                // this image's exposure gain
  double noise_sigma = 0.0;         // grey levels
  cv::Mat illumination;             // CV_32F brightness factors of the image's size, or empty
};
struct EffectSettings {
  bool distortion = false;
  double exposure_s = 0.0;          // 0 = no motion blur
  double readout_s = 0.0;           // rolling-shutter readout time; 0 = global shutter
  double vignetting = 0.0;
  double gain_sigma = 0.0;
  double noise_sigma = 0.0;
  int jpeg_quality = 95;
  CloudShadowSettings cloud_shadows;
  // The sun follows the flight's clock: each image lit by the scene's sun moved by as much as the
  // real sun moves (azimuth, elevation; scenes/sun.hpp at the anchor) between start_utc and the
  // image's time: ~0.25 degrees a minute, so shadows turn along a long flight. Rendered per image
  // (a POV-Ray declaration before the scene), not a post-render effect.
  bool sun_motion = false;
};
EffectSettings parse_effects(const ConfigNode& node);  // {distortion, exposure_s, readout_s, vignetting, gain_sigma, noise_sigma, jpeg_quality, cloud_shadows, sun_motion}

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
