#include "pitlab/validation/dense_score.hpp"

#include <tbb/parallel_for.h>

#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <numbers>
#include <random>

#include "pitlab/core/error.hpp"
#include "pitlab/core/kdtree.hpp"
#include "pitlab/core/rng.hpp"

namespace pitlab::validation {
namespace {

Eigen::Vector3d vec(const MeshPoint& p) { return {p.x(), p.y(), p.z()}; }

double slope_deg(const Eigen::Vector3d& unit_normal) { return std::acos(std::min(1.0, std::abs(unit_normal.z()))) * 180.0 / std::numbers::pi; }

int class_of(const std::vector<SlopeClass>& classes, double slope) {
  for (std::size_t k = 0; k < classes.size(); ++k)
    if (slope >= classes[k].min_deg && slope < classes[k].max_deg) return static_cast<int>(k);
  return -1;
}

struct Sample {
  Eigen::Vector3d x, n;
};

// Samples spread over each face in proportion to its area (the remainder carried from face to
// face, so the count is area / spacing^2 to within one), uniform inside the triangle.
std::vector<Sample> sample_mesh(const Mesh& mesh, double spacing, std::uint64_t seed) {
  double area = 0.0;
  for (auto f : mesh.faces()) {
    auto h = mesh.halfedge(f);
    const Eigen::Vector3d a = vec(mesh.point(mesh.source(h))), b = vec(mesh.point(mesh.target(h))), c = vec(mesh.point(mesh.target(mesh.next(h))));
    area += 0.5 * (b - a).cross(c - a).norm();
  }
  if (area / (spacing * spacing) > 5e7)
    throw InputError({}, fmt::format("dense score: {:.0f} m^2 of surface at {} m spacing would take more than 50 million samples", area, spacing));
  Rng rng = make_rng(seed, "dense_score.samples");
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::vector<Sample> out;
  double carry = 0.0;
  for (auto f : mesh.faces()) {
    auto h = mesh.halfedge(f);
    const Eigen::Vector3d a = vec(mesh.point(mesh.source(h))), b = vec(mesh.point(mesh.target(h))), c = vec(mesh.point(mesh.target(mesh.next(h))));
    const Eigen::Vector3d cr = (b - a).cross(c - a);
    if (!(cr.norm() > 0)) continue;
    carry += 0.5 * cr.norm() / (spacing * spacing);
    const Eigen::Vector3d n = cr.normalized();
    for (; carry >= 1.0; carry -= 1.0) {
      double r1 = u01(rng), r2 = u01(rng);
      if (r1 + r2 > 1.0) r1 = 1.0 - r1, r2 = 1.0 - r2;
      out.push_back({a + r1 * (b - a) + r2 * (c - a), n});
    }
  }
  return out;
}

// Whether an image shows x: in front of the camera, inside its frame, the face turned towards it
// and nothing of the mesh between them (a tolerance of 1 cm or 1e-4 of the range at x).
bool shows(const Camera& cam, const Pose& pose, const RayCaster& caster, const Sample& s) {
  const Eigen::Vector3d to_cam = pose.centre - s.x;
  if (!(s.n.dot(to_cam) > 0)) return false;
  const Eigen::Vector3d pc = pose.cam_from_world_point(s.x);
  if (!(pc.z() > 0)) return false;
  const auto px = cam.project(pc);
  if (!px || px->x() < 0 || px->y() < 0 || px->x() > cam.width_px - 1 || px->y() > cam.height_px - 1) return false;
  return caster.visible(pose.centre, s.x, std::max(0.01, 1e-4 * to_cam.norm()));
}

DenseScoreAt score_at(double tau, std::size_t points_within, std::size_t points, std::size_t samples_within, std::size_t samples) {
  DenseScoreAt r;
  r.tau_m = tau;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  r.accuracy = points ? static_cast<double>(points_within) / static_cast<double>(points) : nan;
  r.completeness = samples ? static_cast<double>(samples_within) / static_cast<double>(samples) : nan;
  r.f_score = r.accuracy + r.completeness > 0 ? 2 * r.accuracy * r.completeness / (r.accuracy + r.completeness) : (std::isnan(r.accuracy + r.completeness) ? nan : 0.0);
  return r;
}

}  // namespace

DenseScore score_dense(const std::vector<Eigen::Vector3d>& all_points, const Mesh& truth, const RayCaster& caster, const Camera& camera,
                       const std::vector<Pose>& poses, const DenseScoreOptions& o) {
  if (o.tau_m.empty()) throw InputError({}, "dense score: no threshold tau given");
  for (double t : o.tau_m)
    if (!(t > 0)) throw InputError({}, fmt::format("dense score: threshold tau must be > 0 (got {})", t));
  if (!(o.sample_spacing_m > 0)) throw InputError({}, fmt::format("dense score: sample spacing must be > 0 (got {})", o.sample_spacing_m));
  auto inside = [&](const Eigen::Vector3d& p) { return !o.area || o.area->contains(p.head<2>()); };
  std::vector<Eigen::Vector3d> points;
  for (const auto& p : all_points)
    if (p.allFinite() && inside(p)) points.push_back(p);
  if (points.empty()) throw InputError({}, "dense score: no point of the cloud inside the area");

  // Samples the cameras saw.
  std::vector<Sample> all = sample_mesh(truth, o.sample_spacing_m, o.seed);
  std::vector<char> seen(all.size(), 0);
  tbb::parallel_for(std::size_t{0}, all.size(), [&](std::size_t i) {
    if (!inside(all[i].x)) return;
    int views = 0;
    for (std::size_t k = 0; k < poses.size() && views < o.min_views; ++k) views += shows(camera, poses[k], caster, all[i]);
    seen[i] = views >= o.min_views ? 1 : 2;
  });
  std::vector<Sample> samples;
  DenseScore r;
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (seen[i] == 1) samples.push_back(all[i]);
    r.samples_unseen += seen[i] == 2;
  }
  if (samples.empty()) throw InputError({}, fmt::format("dense score: no sample of the true surface inside the area is seen in {} images", o.min_views));
  r.points = points.size(), r.samples = samples.size();

  // Accuracy: each point's distance to the mesh and the slope of its nearest face.
  std::vector<double> point_d(points.size()), sample_d(samples.size());
  std::vector<int> point_class(points.size()), sample_class(samples.size());
  tbb::parallel_for(std::size_t{0}, points.size(), [&](std::size_t i) {
    const RayCaster::Nearest nr = caster.nearest(points[i]);
    point_d[i] = std::abs(nr.signed_distance);
    point_class[i] = class_of(o.classes, slope_deg(nr.normal));
  });
  // Completeness: each sample's distance to the nearest point.
  const KdTree3 tree(points);
  tbb::parallel_for(std::size_t{0}, samples.size(), [&](std::size_t i) {
    double d2 = 0.0;
    tree.nearest(samples[i].x, &d2);
    sample_d[i] = std::sqrt(d2);
    sample_class[i] = class_of(o.classes, slope_deg(samples[i].n));
  });
  const std::size_t nc = o.classes.size();
  r.classes.resize(nc);
  for (std::size_t k = 0; k < nc; ++k) r.classes[k].name = o.classes[k].name;
  for (int c : point_class)
    if (c >= 0) ++r.classes[static_cast<std::size_t>(c)].points;
  for (int c : sample_class)
    if (c >= 0) ++r.classes[static_cast<std::size_t>(c)].samples;
  for (double tau : o.tau_m) {
    std::size_t points_within = 0, samples_within = 0;
    std::vector<std::size_t> pw(nc, 0), sw(nc, 0);
    for (std::size_t i = 0; i < points.size(); ++i) {
      if (point_d[i] > tau) continue;
      ++points_within;
      if (point_class[i] >= 0) ++pw[static_cast<std::size_t>(point_class[i])];
    }
    for (std::size_t i = 0; i < samples.size(); ++i) {
      if (sample_d[i] > tau) continue;
      ++samples_within;
      if (sample_class[i] >= 0) ++sw[static_cast<std::size_t>(sample_class[i])];
    }
    r.at.push_back(score_at(tau, points_within, r.points, samples_within, r.samples));
    for (std::size_t k = 0; k < nc; ++k) r.classes[k].at.push_back(score_at(tau, pw[k], r.classes[k].points, sw[k], r.classes[k].samples));
  }
  return r;
}

}  // namespace pitlab::validation
