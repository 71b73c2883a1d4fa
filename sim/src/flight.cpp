#include "pitlab/sim/flight.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <numbers>

namespace pitlab::sim {
namespace {

constexpr double kDeg = std::numbers::pi / 180;

// The part of a ring between the lines v = lo and v = hi, v = p . axis (Sutherland-Hodgman
// against two half-planes); empty when the band misses it.
Ring clip_band(const Ring& ring, const Eigen::Vector2d& axis, double lo, double hi) {
  auto clip = [&](const Ring& in, double c, double sign) {
    Ring out;
    for (std::size_t i = 0; i < in.size(); ++i) {
      const Eigen::Vector2d a = in[i], b = in[(i + 1) % in.size()];
      const double da = sign * (a.dot(axis) - c), db = sign * (b.dot(axis) - c);
      if (da >= 0) out.push_back(a);
      if ((da >= 0) != (db >= 0)) out.push_back(a + (b - a) * (da / (da - db)));
    }
    return out;
  };
  return clip(clip(ring, lo, 1.0), hi, -1.0);
}

}  // namespace

PlanOptions parse_plan(const ConfigNode& n) {
  PlanOptions o;
  o.where = n.location();
  if (n.has("area_vertices_m")) {
    for (const auto& v : n.table<double>("area_vertices_m", 2)) o.area_vertices.emplace_back(v[0], v[1]);
    if (o.area_vertices.size() < 3) throw n.error_at("area_vertices_m", "an area needs at least 3 vertices");
    if (signed_area(o.area_vertices) < 0) std::reverse(o.area_vertices.begin(), o.area_vertices.end());
    o.area = "vertices";
  } else {
    o.area = n.get<std::string>("area", o.area);
    if (o.area != "extent" && o.area != "mask")
      throw n.error_at("area", fmt::format("area must be extent or mask (or give area_vertices_m), not '{}'", o.area));
  }
  if (auto v = n.child("video")) {
    o.video.enabled = true;
    o.video.fps = v->get("fps", o.video.fps, Range{0.0, 1000.0, true, false});
    o.speed_mps = v->get("speed_mps", 1.0, Range::positive());
    for (const auto& p : v->table<double>("path_m", 3)) o.video.path_m.emplace_back(p[0], p[1], p[2]);
    if (o.video.path_m.size() < 2) throw v->error_at("path_m", "a video path needs at least 2 waypoints [x, y, z]");
    if (v->has("look_at_m")) {
      const auto a = v->list<double>("look_at_m");
      if (a.size() != 3) throw v->error_at("look_at_m", "look_at_m must be [x, y, z]");
      o.video.look_at_m = Eigen::Vector3d(a[0], a[1], a[2]);
    } else {
      o.video.look_azimuth_deg = v->require<double>("look_azimuth_deg", Range::half_open(0, 360));
      o.video.look_elevation_deg = v->get("look_elevation_deg", 0.0, Range::closed(-90, 60));
    }
    v->finish();
    n.finish();
    return o;
  }
  o.altitude_agl_m = n.require<double>("altitude_agl_m", Range::positive());
  const std::string ref = n.get<std::string>("altitude_reference", "datum");
  if (ref != "datum" && ref != "terrain")
    throw n.error_at("altitude_reference", fmt::format("altitude_reference must be datum or terrain, not '{}'", ref));
  o.terrain_following = ref == "terrain";
  if (n.has("datum_m")) o.datum_m = n.require<double>("datum_m");
  o.forward_overlap = n.get("forward_overlap", o.forward_overlap, Range::half_open(0.0, 0.95));
  o.side_overlap = n.get("side_overlap", o.side_overlap, Range::half_open(0.0, 0.95));
  const std::string platform = n.get<std::string>("platform", "multirotor");
  if (platform != "multirotor" && platform != "fixed_wing")
    throw n.error_at("platform", fmt::format("platform must be multirotor or fixed_wing, not '{}'", platform));
  o.platform = platform == "fixed_wing" ? Platform::FixedWing : Platform::Multirotor;
  o.speed_mps = n.get("speed_mps", o.platform == Platform::FixedWing ? 50.0 / 3.6 : 5.0, Range::positive());
  if (n.has("trigger_rate_hz")) {
    if (n.has("forward_overlap"))
      throw n.error_at("trigger_rate_hz", "give forward_overlap or trigger_rate_hz (with speed_mps), not both");
    o.trigger_rate_hz = n.require<double>("trigger_rate_hz", Range::positive());
  }
  o.direction_deg = n.get("direction_deg", o.direction_deg, Range::half_open(0, 360));
  const std::string pattern = n.get<std::string>("pattern", "grid");
  if (pattern != "grid" && pattern != "double_grid")
    throw n.error_at("pattern", fmt::format("pattern must be grid or double_grid, not '{}'", pattern));
  o.pattern = pattern == "double_grid" ? Pattern::DoubleGrid : Pattern::Grid;
  o.oblique_pitch_deg = n.get("oblique_pitch_deg", o.oblique_pitch_deg, Range::closed(0, 60));
  o.fixed_wing_pitch_deg = n.get("fixed_wing_pitch_deg", o.fixed_wing_pitch_deg, Range::closed(-20, 20));
  n.finish();
  return o;
}

Eigen::Matrix3d world_from_camera(double yaw_deg, double pitch_deg, double roll_deg) {
  Eigen::Matrix3d nadir;  // image right = east, image down = south, viewing direction = down
  nadir << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  return Eigen::AngleAxisd(-yaw_deg * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix() * nadir *
         Eigen::AngleAxisd(pitch_deg * kDeg, Eigen::Vector3d::UnitX()).toRotationMatrix() *
         Eigen::AngleAxisd(roll_deg * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

namespace {

FlightPlan plan_video(const PlanOptions& o, FlightPlan p, const RayCaster& ground) {
  const VideoOptions& v = o.video;
  const double step = o.speed_mps / v.fps;
  double along = 0.0, t = 0.0;
  for (std::size_t k = 0; k + 1 < v.path_m.size(); ++k) {
    const Eigen::Vector3d a = v.path_m[k], b = v.path_m[k + 1];
    const double len = (b - a).norm();
    for (; along <= len + 1e-9; along += step, t += 1.0 / v.fps) {
      Shot s;
      s.pose.centre = a + (b - a) * (len > 0 ? along / len : 0.0);
      const Eigen::Vector3d d = v.look_at_m ? Eigen::Vector3d((*v.look_at_m - s.pose.centre).normalized())
                                            : Eigen::Vector3d(std::sin(v.look_azimuth_deg * kDeg) * std::cos(v.look_elevation_deg * kDeg),
                                                              std::cos(v.look_azimuth_deg * kDeg) * std::cos(v.look_elevation_deg * kDeg),
                                                              std::sin(v.look_elevation_deg * kDeg));
      // Pitch is measured from nadir: a horizontal view is pitch 90 with the image top up.
      s.yaw_deg = std::fmod(std::atan2(d.x(), d.y()) / kDeg + 360.0, 360.0);
      s.pitch_deg = 90.0 + std::asin(std::clamp(d.z(), -1.0, 1.0)) / kDeg;
      s.pose.world_from_cam = world_from_camera(s.yaw_deg, s.pitch_deg, 0.0);
      s.time_s = t;
      s.line = static_cast<int>(k);
      s.name = fmt::format("FRAME_{:05d}.jpg", p.shots.size() + 1);
      p.shots.push_back(s);
    }
    along -= len;
    p.length_m += len;
  }
  p.lines = static_cast<int>(v.path_m.size() - 1);
  p.trigger_distance_m = step;
  p.duration_s = p.shots.empty() ? 0.0 : p.shots.back().time_s;
  // The GSD at the mean range along the central rays (on the surface they meet).
  double range = 0.0;
  int hits = 0;
  for (const Shot& s : p.shots)
    if (const auto h = ground.first_hit(s.pose.centre, s.pose.viewing_direction())) range += h->distance, ++hits;
  p.video_range_m = hits > 0 ? range / hits : 0.0;
  p.rendered_gsd_m = p.video_range_m / p.camera.fx_px;
  p.gsd_m = p.video_range_m * p.sensor.pixel_pitch_mm() / p.sensor.focal_mm;
  return p;
}

}  // namespace

FlightPlan plan_flight(const PlanOptions& o, const CameraChoice& cam, const Ring& area, const RayCaster& ground) {
  auto error = [&](const std::string& key, const std::string& message) {
    return InputError({o.where.file, o.where.line, o.where.column, fmt::format("key 'plan.{}'", key)}, message);
  };
  FlightPlan p;
  p.sensor = cam.sensor;
  p.scale = cam.scale;
  p.camera = intrinsics(cam.sensor, cam.scale);
  if (const std::string problem = p.camera.problem(); !problem.empty()) throw error("camera", problem);
  p.area = area;
  if (o.video.enabled) return plan_video(o, p, ground);
  const SensorModel& s = cam.sensor;
  const double h = o.altitude_agl_m;
  p.gsd_m = ground_sample_distance(s, h);
  p.rendered_gsd_m = h / p.camera.fx_px;
  p.swath_m = h * s.sensor_width_mm / s.focal_mm;
  p.footprint_along_m = h * s.sensor_height_mm / s.focal_mm;
  p.line_spacing_m = p.swath_m * (1 - o.side_overlap);
  p.side_overlap = o.side_overlap;
  p.trigger_distance_m = o.trigger_rate_hz ? o.speed_mps / *o.trigger_rate_hz : p.footprint_along_m * (1 - o.forward_overlap);
  p.forward_overlap = 1 - p.trigger_distance_m / p.footprint_along_m;
  if (p.forward_overlap < 0)
    throw error("trigger_rate_hz", fmt::format("at {} m/s and {} Hz the images are {:.1f} m apart, more than their {:.1f} m "
                                               "footprint: there is no forward overlap",
                                               o.speed_mps, *o.trigger_rate_hz, p.trigger_distance_m, p.footprint_along_m));

  // Ground heights over the area: the datum and the highest terrain.
  const Bounds2 box = bounds_of(area);
  double sum = 0.0, highest = -INFINITY;
  int count = 0;
  for (int j = 0; j <= 40; ++j)
    for (int i = 0; i <= 40; ++i) {
      const Eigen::Vector2d q = box.min + (box.max - box.min).cwiseProduct(Eigen::Vector2d(i / 40.0, j / 40.0));
      if (const auto z = ground.height(q.x(), q.y())) sum += *z, ++count, highest = std::max(highest, *z);
    }
  if (count == 0) throw error("area", "the flight area lies outside the scene");
  p.datum_m = o.datum_m ? *o.datum_m : sum / count;
  if (!o.terrain_following && p.datum_m + h <= highest)
    throw error("altitude_agl_m", fmt::format("{} m above the datum ({:.2f} m) is below the highest terrain under the flight "
                                              "({:.2f} m)",
                                              h, p.datum_m, highest));

  auto fly = [&](double direction_deg, int first_line) {
    const Eigen::Vector2d u(std::sin(direction_deg * kDeg), std::cos(direction_deg * kDeg)), v(u.y(), -u.x());
    double vmin = INFINITY, vmax = -INFINITY;
    for (const auto& q : area) vmin = std::min(vmin, q.dot(v)), vmax = std::max(vmax, q.dot(v));
    const int n = std::max(1, static_cast<int>(std::ceil((vmax - vmin) / p.line_spacing_m - 1e-9)) + 1);
    int line = first_line;
    for (int k = 0; k < n; ++k) {
      const double vk = (vmin + vmax) / 2 + (k - (n - 1) / 2.0) * p.line_spacing_m;
      const Ring band = clip_band(area, v, vk - p.swath_m / 2, vk + p.swath_m / 2);
      if (band.size() < 3) continue;
      double umin = INFINITY, umax = -INFINITY;
      for (const auto& q : band) umin = std::min(umin, q.dot(u)), umax = std::max(umax, q.dot(u));
      // Half a footprint beyond each end, so that the area's edges are seen as often as its middle.
      umin -= p.footprint_along_m / 2, umax += p.footprint_along_m / 2;
      const int m = std::max(1, static_cast<int>(std::ceil((umax - umin) / p.trigger_distance_m - 1e-9)) + 1);
      const bool reverse = (line - first_line) % 2 == 1;  // serpentine
      const double yaw = std::fmod(direction_deg + (reverse ? 180.0 : 0.0), 360.0);
      for (int jj = 0; jj < m; ++jj) {
        const int j = reverse ? m - 1 - jj : jj;
        const double uj = (umin + umax) / 2 + (j - (m - 1) / 2.0) * p.trigger_distance_m;
        const Eigen::Vector2d xy = uj * u + vk * v;
        double z = p.datum_m + h;
        if (o.terrain_following) {
          const auto g = ground.height(xy.x(), xy.y());
          z = (g ? *g : p.datum_m) + h;
        }
        Shot shot;
        shot.line = line;
        shot.yaw_deg = yaw;
        shot.pitch_deg = o.oblique_pitch_deg - (o.platform == Platform::FixedWing ? o.fixed_wing_pitch_deg : 0.0);
        shot.pose.centre = {xy.x(), xy.y(), z};
        shot.pose.world_from_cam = world_from_camera(shot.yaw_deg, shot.pitch_deg, 0.0);
        p.shots.push_back(shot);
      }
      ++line;
    }
    return line;
  };
  int next = fly(o.direction_deg, 0);
  if (o.pattern == Pattern::DoubleGrid) next = fly(std::fmod(o.direction_deg + 90.0, 360.0), next);
  p.lines = next;
  if (p.shots.empty()) throw error("area", "no flight line crosses the area");
  double t = 0.0;
  for (std::size_t i = 0; i < p.shots.size(); ++i) {
    if (i > 0) p.length_m += (p.shots[i].pose.centre - p.shots[i - 1].pose.centre).norm();
    t = p.length_m / o.speed_mps;
    p.shots[i].time_s = t;
    p.shots[i].name = fmt::format("IMG_{:04d}.jpg", i + 1);
  }
  p.duration_s = t;
  return p;
}

Ring footprint(const Shot& shot, const Camera& camera, const RayCaster& ground, double datum_m) {
  Ring out;
  const double w = camera.width_px - 0.5, hgt = camera.height_px - 0.5;
  for (const auto& px : {Eigen::Vector2d(-0.5, -0.5), Eigen::Vector2d(w, -0.5), Eigen::Vector2d(w, hgt), Eigen::Vector2d(-0.5, hgt)}) {
    const Eigen::Vector3d d = shot.pose.world_from_cam * *camera.ray(px);
    const Eigen::Vector3d& c = shot.pose.centre;
    if (const auto hit = ground.first_hit(c, d)) out.push_back(hit->point.head<2>());
    else if (d.z() < 0) out.push_back((c + d * ((datum_m - c.z()) / d.z())).head<2>());
    else out.push_back(c.head<2>() + 1e4 * d.head<2>().normalized());  // above the horizon
  }
  if (signed_area(out) < 0) std::reverse(out.begin(), out.end());
  return out;
}

Coverage coverage(const FlightPlan& p, const RayCaster& ground, int samples) {
  const Bounds2 box = bounds_of(p.area);
  const Eigen::Vector2d size = box.max - box.min;
  const double cell = std::sqrt(size.x() * size.y() / samples);
  Coverage c;
  const Polygon poly{Frame(), p.area, {}};
  int one = 0, two = 0, three = 0;
  for (double y = box.min.y() + cell / 2; y < box.max.y(); y += cell)
    for (double x = box.min.x() + cell / 2; x < box.max.x(); x += cell) {
      const Eigen::Vector2d q(x, y);
      if (!poly.contains(q)) continue;
      const auto z = ground.height(x, y);
      if (!z) continue;
      const Eigen::Vector3d g(x, y, *z);
      int seen = 0;
      for (const Shot& s : p.shots) {
        const auto px = p.camera.project(s.pose.cam_from_world_point(g));
        if (px && p.camera.in_image(*px)) ++seen;
      }
      ++c.samples;
      one += seen >= 1;
      two += seen >= 2;
      three += seen >= 3;
    }
  if (c.samples > 0)
    c.at_least_1 = double(one) / c.samples, c.at_least_2 = double(two) / c.samples, c.at_least_3 = double(three) / c.samples;
  return c;
}

}  // namespace pitlab::sim
