// Survey cameras: a sensor (pixels, physical size) behind a lens of known focal length, and the
// pinhole + Brown-Conrady intrinsics (core/camera.hpp) it gives at full or reduced resolution.
//
// Presets are the seeds' cameras:
//   canon_s100        Canon PowerShot S100, 4000 x 3000 px on 7.44 x 5.58 mm, zoom 5.2-26 mm
//                     (seed 000's fixed-wing survey; default focal 5.2 mm, the wide end)
//   canon_5d_mark_ii  Canon EOS 5D Mark II, 5616 x 3744 px on 36 x 24 mm (seed 001), 35 mm lens
//   dji_fc6310s       DJI Phantom 4 Pro FC6310S, 5472 x 3648 px, 2.41 um pixels, 8.8 mm (seed 002)
//   video_640         seed 003's video camera: 640 x 480 px with a 37.5 x 28.6 degree field of view
//                     (modelled as a 4.8 x 3.6 mm sensor behind a 7.05 mm lens)
#pragma once

#include <string>
#include <vector>

#include "pitlab/core/camera.hpp"
#include "pitlab/core/config.hpp"

namespace pitlab::sim {

struct SensorModel {
  std::string preset;      // empty for a user-defined camera
  std::string make, model; // EXIF Make / Model
  int width_px = 0, height_px = 0;
  double sensor_width_mm = 0.0, sensor_height_mm = 0.0;
  double focal_mm = 0.0;
  double min_focal_mm = 0.0, max_focal_mm = 0.0;  // zoom range (equal for a prime lens)
  Distortion distortion;   // the lens's, in normalised coordinates (applied as a post-render effect)
  double pixel_pitch_mm() const { return sensor_width_mm / width_px; }
};

std::vector<std::string> camera_preset_names();
// Throws std::invalid_argument naming the known presets.
SensorModel camera_preset(const std::string& name);

// The `camera` node of a flight file: {preset: NAME, focal_mm: F, scale: S} or a full user camera
// {make, model, width_px, height_px, sensor_width_mm, sensor_height_mm, focal_mm, distortion:
// {k1, k2, k3, p1, p2}}. `scale` (default 1) is returned separately: the render resolution factor.
struct CameraChoice {
  SensorModel sensor;
  double scale = 1.0;
};
CameraChoice parse_camera(const ConfigNode& node);

// Intrinsics of the sensor rendered at `scale` x its resolution: the image size rounds to whole
// pixels and the focal length in pixels scales with it (fx = focal / pitch x W' / W), the principal
// point stays at the image centre ((W' - 1) / 2 in OpenCV's convention), distortion coefficients
// (normalised) are unchanged, so every ray keeps its direction.
Camera intrinsics(const SensorModel& sensor, double scale = 1.0);

// Ground sample distance of a nadir image at height h_m above flat ground: h x pitch / focal. m/px.
double ground_sample_distance(const SensorModel& sensor, double h_m);

}  // namespace pitlab::sim
