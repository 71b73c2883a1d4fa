#include "pitlab/sim/camera_model.hpp"

#include <cmath>
#include <fmt/format.h>
#include <numbers>
#include <stdexcept>

namespace pitlab::sim {

std::vector<std::string> camera_preset_names() { return {"canon_s100", "canon_5d_mark_ii", "dji_fc6310s", "video_640"}; }

SensorModel camera_preset(const std::string& name) {
  SensorModel s;
  s.preset = name;
  if (name == "canon_s100") {
    s = {name, "Canon", "Canon PowerShot S100", 4000, 3000, 7.44, 5.58, 5.2, 5.2, 26.0, {}};
  } else if (name == "canon_5d_mark_ii") {
    s = {name, "Canon", "Canon EOS 5D Mark II", 5616, 3744, 36.0, 24.0, 35.0, 35.0, 35.0, {}};
  } else if (name == "dji_fc6310s") {
    s = {name, "DJI", "FC6310S", 5472, 3648, 5472 * 2.41e-3, 3648 * 2.41e-3, 8.8, 8.8, 8.8, {}};
  } else if (name == "video_640") {
    // 37.5 degrees across 4.8 mm: f = 2.4 / tan(18.75 deg) = 7.05 mm, and then 28.6 degrees on 3.6 mm.
    const double f = 2.4 / std::tan(18.75 * std::numbers::pi / 180);
    s = {name, "pitlab", "video 640x480", 640, 480, 4.8, 3.6, f, f, f, {}};
  } else {
    std::string known;
    for (const auto& n : camera_preset_names()) known += (known.empty() ? "" : ", ") + n;
    throw std::invalid_argument(fmt::format("unknown camera preset '{}' (known: {})", name, known));
  }
  return s;
}

CameraChoice parse_camera(const ConfigNode& n) {
  CameraChoice c;
  if (n.has("preset")) {
    try {
      c.sensor = camera_preset(n.require<std::string>("preset"));
    } catch (const std::invalid_argument& e) {
      throw n.error_at("preset", e.what());
    }
    if (n.has("focal_mm")) {
      const double f = n.require<double>("focal_mm", Range::positive());
      if (f < c.sensor.min_focal_mm - 1e-9 || f > c.sensor.max_focal_mm + 1e-9)
        throw n.error_at("focal_mm", fmt::format("{} has a {}-{} mm lens; {} mm is outside it", c.sensor.model,
                                                 c.sensor.min_focal_mm, c.sensor.max_focal_mm, f));
      c.sensor.focal_mm = f;
    }
  } else {
    SensorModel& s = c.sensor;
    s.make = n.get<std::string>("make", "pitlab");
    s.model = n.get<std::string>("model", "user camera");
    s.width_px = n.require<int>("width_px", Range::closed(16, 100000));
    s.height_px = n.require<int>("height_px", Range::closed(16, 100000));
    s.sensor_width_mm = n.require<double>("sensor_width_mm", Range::positive());
    s.sensor_height_mm = n.get("sensor_height_mm", s.sensor_width_mm * s.height_px / s.width_px, Range::positive());
    s.focal_mm = n.require<double>("focal_mm", Range::positive());
    s.min_focal_mm = s.max_focal_mm = s.focal_mm;
  }
  if (auto d = n.child("distortion")) {
    Distortion& k = c.sensor.distortion;
    k.k1 = d->get("k1", 0.0), k.k2 = d->get("k2", 0.0), k.k3 = d->get("k3", 0.0);
    k.p1 = d->get("p1", 0.0), k.p2 = d->get("p2", 0.0);
    d->finish();
  }
  c.scale = n.get("scale", 1.0, Range{0.0, 1.0, true, false});
  n.finish();
  return c;
}

Camera intrinsics(const SensorModel& s, double scale) {
  Camera c;
  c.model = s.model;
  c.width_px = std::max(1, static_cast<int>(std::lround(s.width_px * scale)));
  c.height_px = std::max(1, static_cast<int>(std::lround(s.height_px * scale)));
  const double pitch_x = s.sensor_width_mm / c.width_px, pitch_y = s.sensor_height_mm / c.height_px;
  c.fx_px = s.focal_mm / pitch_x;
  c.fy_px = s.focal_mm / pitch_y;
  c.cx_px = (c.width_px - 1) / 2.0;
  c.cy_px = (c.height_px - 1) / 2.0;
  c.distortion = s.distortion;
  return c;
}

double ground_sample_distance(const SensorModel& s, double h_m) { return h_m * s.pixel_pitch_mm() / s.focal_mm; }

}  // namespace pitlab::sim
