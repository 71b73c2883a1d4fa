#include "pitlab/sim/raycast.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <numbers>
#include <random>

#include "pitlab/core/error.hpp"
#include "pitlab/core/rng.hpp"

namespace pitlab::sim {
namespace {

constexpr double kDeg = std::numbers::pi / 180;

struct Sample {
  Eigen::Vector3d truth, measured;
  double sigma_depth = 0.0;
  int views = 0;
};

// Two unit vectors perpendicular to d.
std::pair<Eigen::Vector3d, Eigen::Vector3d> perpendiculars(const Eigen::Vector3d& d) {
  const Eigen::Vector3d a = std::abs(d.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
  const Eigen::Vector3d u = d.cross(a).normalized();
  return {u, d.cross(u)};
}

PointCloud to_cloud(const std::vector<Sample>& samples, const Frame& frame, bool photogrammetric) {
  PointCloud c;
  c.frame = frame;
  // All fields first: add_field may reallocate the field list.
  for (const char* name : {"true_x", "true_y", "true_z"}) c.add_field(name);
  if (photogrammetric) c.add_field("sigma_depth_m", ValueType::Float32), c.add_field("views", ValueType::UInt8);
  std::vector<double>&tx = c.field("true_x")->values, &ty = c.field("true_y")->values, &tz = c.field("true_z")->values;
  for (const Sample& s : samples) {
    c.positions.push_back(s.measured);
    tx.push_back(s.truth.x()), ty.push_back(s.truth.y()), tz.push_back(s.truth.z());
    if (photogrammetric) c.field("sigma_depth_m")->values.push_back(s.sigma_depth), c.field("views")->values.push_back(s.views);
  }
  return c;
}

}  // namespace

PointCloud raycast_cloud(const FlightPlan& plan, const RayCaster& ground, const RaycastOptions& o, const Frame& frame,
                         Eigen::Vector3d* georef) {
  const Camera& cam = plan.camera;
  Camera ideal = cam;  // the renders are ideal pinhole images: rays and projections without distortion
  ideal.distortion = {};
  const double f = cam.fx_px;
  std::vector<std::vector<Sample>> per_image(plan.shots.size());
  tbb::parallel_for(std::size_t(0), plan.shots.size(), [&](std::size_t i) {
    const Shot& ref = plan.shots[i];
    Rng rng(derive_seed(o.seed, "raycast:" + ref.name));
    std::normal_distribution<double> unit(0.0, 1.0);
    auto sees = [&](std::size_t j, const Eigen::Vector3d& p) {
      const auto px = ideal.project(plan.shots[j].pose.cam_from_world_point(p));
      return px && ideal.in_image(*px) && ground.visible(plan.shots[j].pose.centre, p, 1e-3);
    };
    std::vector<std::pair<double, std::size_t>> nearer;
    for (double y = 0; y < cam.height_px; y += o.spacing_px)
      for (double x = 0; x < cam.width_px; x += o.spacing_px) {
        const Eigen::Vector3d d = ref.pose.world_from_cam * *ideal.ray({x, y});
        const auto hit = ground.first_hit(ref.pose.centre, d);
        if (!hit) continue;
        const Eigen::Vector3d p = hit->point;
        // Keep the point only in the image whose centre is horizontally nearest to it among the
        // images that see it (dense matching takes the best view as reference; the nearest
        // camera overall may not see the floor at the foot of a wall).
        const double own = (ref.pose.centre - p).head<2>().squaredNorm();
        nearer.clear();
        for (std::size_t j = 0; j < plan.shots.size(); ++j) {
          const double dj = (plan.shots[j].pose.centre - p).head<2>().squaredNorm();
          if (j != i && (dj < own || (dj == own && j < i))) nearer.emplace_back(dj, j);
        }
        std::sort(nearer.begin(), nearer.end());
        if (std::any_of(nearer.begin(), nearer.end(), [&](const auto& n) { return sees(n.second, p); })) continue;
        Sample s;
        s.truth = p;
        s.views = 1;
        double base = 0.0;
        for (std::size_t j = 0; j < plan.shots.size(); ++j) {
          if (j == i || !sees(j, p)) continue;
          ++s.views;
          // The base perpendicular to the reference ray is what gives parallax.
          const Eigen::Vector3d b = plan.shots[j].pose.centre - ref.pose.centre;
          base = std::max(base, (b - b.dot(d.normalized()) * d.normalized()).norm());
        }
        if (s.views < o.min_views || base <= 0) continue;
        const double dist = (p - ref.pose.centre).norm();
        s.sigma_depth = dist * dist / (base * f) * o.matching_sigma_px;
        const double sigma_cross = dist / f * o.matching_sigma_px;
        const Eigen::Vector3d along = d.normalized();
        const auto [u, v] = perpendiculars(along);
        const double nv = unit(rng), nu = unit(rng), nd = unit(rng);  // in this order: core/rng.hpp
        s.measured = p + s.sigma_depth * nd * along + sigma_cross * (nu * u + nv * v);
        per_image[i].push_back(s);
      }
  });
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  if (o.control_points > 0) {
    Rng rng = make_rng(o.seed, "georeference");
    std::normal_distribution<double> unit(0.0, 1.0);
    const double n = std::sqrt(static_cast<double>(o.control_points));
    offset = {o.survey.sigma_h_m / n * unit(rng), o.survey.sigma_h_m / n * unit(rng), o.survey.sigma_v_m / n * unit(rng)};
  }
  if (georef) *georef = offset;
  std::vector<Sample> all;
  for (auto& v : per_image)
    for (auto& s : v) {
      s.measured += offset;
      all.push_back(s);
    }
  return to_cloud(all, frame, true);
}

std::vector<CloudCheckPoint> cloud_check_points(const PointCloud& cloud, const GcpSet& truth, const GcpSet& surveyed, double radius_m) {
  const auto *tx = cloud.field("true_x"), *ty = cloud.field("true_y"), *tz = cloud.field("true_z");
  if (!tx || !ty || !tz) throw Error("cloud_check_points: the cloud has no true_x/y/z fields (not a ray-cast cloud)");
  std::vector<CloudCheckPoint> out;
  for (const Gcp* g : truth.with_role(GcpRole::Check)) {
    const Gcp* s = surveyed.find(g->id);
    if (!s) continue;
    CloudCheckPoint c;
    c.id = g->id;
    for (std::size_t i = 0; i < cloud.size(); ++i)
      if ((cloud.positions[i].head<2>() - g->position.head<2>()).squaredNorm() <= radius_m * radius_m) {
        c.error += cloud.positions[i] - Eigen::Vector3d(tx->values[i], ty->values[i], tz->values[i]);
        ++c.points;
      }
    if (c.points == 0) continue;
    c.error = g->position + c.error / static_cast<double>(c.points) - s->position;
    out.push_back(c);
  }
  return out;
}

PointCloud laser_scan(const RayCaster& ground, const ScanOptions& o, const Frame& frame) {
  const int n_az = std::max(1, static_cast<int>(std::floor((o.azimuth_to_deg - o.azimuth_from_deg) / o.step_deg)));
  const int n_el = std::max(1, static_cast<int>(std::floor((o.elevation_to_deg - o.elevation_from_deg) / o.step_deg)) + 1);
  std::vector<std::vector<Sample>> rows(static_cast<std::size_t>(n_el));
  tbb::parallel_for(0, n_el, [&](int k) {
    Rng rng(derive_seed(o.seed, "scan:" + std::to_string(k)));
    std::normal_distribution<double> unit(0.0, 1.0);
    const double el = (o.elevation_from_deg + k * o.step_deg) * kDeg;
    for (int a = 0; a < n_az; ++a) {
      const double az = (o.azimuth_from_deg + a * o.step_deg) * kDeg;
      const Eigen::Vector3d d(std::sin(az) * std::cos(el), std::cos(az) * std::cos(el), std::sin(el));
      const auto hit = ground.first_hit(o.station, d);
      if (!hit || hit->distance < o.min_range_m || hit->distance > o.max_range_m) continue;
      // The scanner reports range and angles; noise on each, then back to a point.
      const double r = hit->distance + o.sigma_range_m * unit(rng);
      const double az_m = az + o.sigma_angle_deg * kDeg * unit(rng), el_m = el + o.sigma_angle_deg * kDeg * unit(rng);
      Sample s;
      s.truth = hit->point;
      s.measured = o.station + r * Eigen::Vector3d(std::sin(az_m) * std::cos(el_m), std::cos(az_m) * std::cos(el_m), std::sin(el_m));
      s.sigma_depth = r;  // kept as the measured range below
      rows[static_cast<std::size_t>(k)].push_back(s);
    }
  });
  std::vector<Sample> all;
  for (auto& r : rows) all.insert(all.end(), r.begin(), r.end());
  PointCloud c = to_cloud(all, frame, false);
  // The station per point, as scanner software exports it, so that normals can be turned to the
  // sensor (M3C2's sensor orientation). All fields added first: add_field may move the others.
  const char* sensor[] = {"sensor_x", "sensor_y", "sensor_z"};
  c.add_field("range_m", ValueType::Float32);  // sized to the cloud, NaN-filled
  for (const char* name : sensor) c.add_field(name, ValueType::Float32);
  auto& range = c.field("range_m")->values;
  for (std::size_t i = 0; i < all.size(); ++i) range[i] = all[i].sigma_depth;
  for (int d = 0; d < 3; ++d) std::ranges::fill(c.field(sensor[d])->values, o.station[d]);
  return c;
}

}  // namespace pitlab::sim
