#include "pitlab/estimators/georef.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <map>

#include "pitlab/core/error.hpp"

namespace pitlab::estimators {

const char* to_string(GeorefMethod m) { return m == GeorefMethod::Helmert ? "helmert" : "gcp-ba"; }

namespace {

// The least-squares point of all the observations (DLT, then the point alone adjusted).
std::optional<Eigen::Vector3d> triangulate_all(const Camera& camera, const std::vector<Pose>& poses,
                                               const std::vector<Observation2D>& observations) {
  if (observations.size() < 2) return std::nullopt;
  // DLT on undistorted normalised coordinates: two rows per view of [x]_x P X = 0.
  Eigen::MatrixXd a(2 * static_cast<Eigen::Index>(observations.size()), 4);
  for (std::size_t k = 0; k < observations.size(); ++k) {
    const Pose& p = poses[static_cast<std::size_t>(observations[k].image)];
    const auto ray = camera.ray(observations[k].pixel);
    if (!ray) return std::nullopt;
    const Eigen::Vector2d x = ray->head<2>() / ray->z();
    Eigen::Matrix<double, 3, 4> P;
    P.leftCols<3>() = p.world_from_cam.transpose();
    P.col(3) = -p.world_from_cam.transpose() * p.centre;
    a.row(2 * static_cast<Eigen::Index>(k)) = x.x() * P.row(2) - P.row(0);
    a.row(2 * static_cast<Eigen::Index>(k) + 1) = x.y() * P.row(2) - P.row(1);
  }
  const Eigen::Vector4d h = Eigen::JacobiSVD<Eigen::MatrixXd>(a, Eigen::ComputeFullV).matrixV().col(3);
  if (std::abs(h(3)) < 1e-12) return std::nullopt;
  BundleProblem b;
  b.camera = camera;
  b.poses = poses;
  b.points = {h.head<3>() / h(3)};
  for (auto ob : observations) ob.point = 0, b.observations.push_back(ob);
  BundleOptions o;
  o.loss = RobustLoss::None;
  o.fixed_images.clear();
  for (std::size_t i = 0; i < poses.size(); ++i) o.fixed_images.insert(static_cast<int>(i));
  o.threads = 1;
  bundle_adjust(b, o);
  for (const auto& ob : observations)
    if (poses[static_cast<std::size_t>(ob.image)].cam_from_world_point(b.points[0]).z() <= 0) return std::nullopt;
  return b.points[0];
}

double reprojection_error_px(const Camera& camera, const Pose& pose, const Eigen::Vector2d& pixel, const Eigen::Vector3d& x) {
  const auto px = camera.project(pose.cam_from_world_point(x));
  return px ? (*px - pixel).norm() : std::numeric_limits<double>::infinity();
}

}  // namespace

std::optional<Eigen::Vector3d> triangulate_views(const Camera& camera, const std::vector<Pose>& poses,
                                                 const std::vector<Observation2D>& observations) {
  if (observations.size() < 3) return triangulate_all(camera, poses, observations);
  // The largest set of observations consistent with the point triangulated from one pair of them
  // (every pair tried: a target has a few to a few dozen), then the point of that set: a target
  // measurement that took a texture saddle or a neighbouring target is left out, as a surveyor
  // drops a misplaced click.
  constexpr double kInlier_px = 3.0;
  std::vector<Observation2D> best;
  double best_sum = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < observations.size(); ++i)
    for (std::size_t j = i + 1; j < observations.size(); ++j) {
      const auto x = triangulate_all(camera, poses, {observations[i], observations[j]});
      if (!x) continue;
      std::vector<Observation2D> in;
      double sum = 0.0;
      for (const auto& ob : observations) {
        const double e = reprojection_error_px(camera, poses[static_cast<std::size_t>(ob.image)], ob.pixel, *x);
        if (e < kInlier_px) in.push_back(ob), sum += e;
      }
      if (in.size() > best.size() || (in.size() == best.size() && sum < best_sum)) best = std::move(in), best_sum = sum;
    }
  return triangulate_all(camera, poses, best.size() >= 2 ? best : observations);
}

namespace {

// Observations of each surveyed target (by id), with image indices checked.
std::map<std::string, std::vector<Observation2D>> by_target(const BundleProblem& m, const std::vector<TargetObservation>& obs) {
  std::map<std::string, std::vector<Observation2D>> out;
  for (const auto& o : obs)
    if (o.image >= 0 && o.image < static_cast<int>(m.poses.size())) out[o.id].push_back({o.image, 0, o.pixel});
  return out;
}

double rmse_of(const Camera& c, const std::vector<Pose>& poses, const std::vector<Observation2D>& obs, const Eigen::Vector3d& x) {
  double s = 0.0;
  for (const auto& o : obs) {
    const auto px = c.project(poses[static_cast<std::size_t>(o.image)].cam_from_world_point(x));
    s += px ? (*px - o.pixel).squaredNorm() : 1e6;
  }
  return std::sqrt(s / static_cast<double>(obs.size()));
}

}  // namespace

GeorefResult georeference(const BundleProblem& model, const GcpSet& gcps, const std::vector<TargetObservation>& observations,
                          const GeorefOptions& o) {
  GeorefResult r;
  r.method = o.method;
  const auto seen = by_target(model, observations);
  std::string unknown;
  for (const auto& [id, obs] : seen)
    if (!gcps.find(id)) unknown += (unknown.empty() ? "" : ", ") + id;
  if (!unknown.empty()) throw InputError({}, "target observations of ids the GCP file does not have: " + unknown);
  for (const Gcp& g : gcps.points)
    if (!seen.count(g.id) || static_cast<int>(seen.at(g.id).size()) < o.min_views) r.unobserved.push_back(g.id);
  // Control targets in the free model.
  std::vector<PointPair> pairs;
  std::string unseen;
  for (const Gcp* g : gcps.with_role(GcpRole::Control)) {
    const auto it = seen.find(g->id);
    if (it == seen.end() || static_cast<int>(it->second.size()) < o.min_views) {
      unseen += (unseen.empty() ? "" : ", ") + g->id;
      continue;
    }
    if (!(g->sigma_m.array() > 0).all()) throw InputError({}, "GCP '" + g->id + "' has a sigma <= 0");
    if (const auto x = triangulate_views(model.camera, model.poses, it->second))
      pairs.push_back({g->id, *x, g->position, Eigen::Vector3d::Zero(), g->sigma_m});
  }
  if (pairs.size() < 3)
    throw InputError({}, fmt::format("georeferencing needs >= 3 control targets seen in >= {} images, got {}{}", o.min_views, pairs.size(),
                                     unseen.empty() ? "" : " (too few observations: " + unseen + ")"));
  if (o.snoop && pairs.size() >= 5) {
    SnoopingResult s = snoop_blunders(pairs, o.helmert);
    r.helmert = std::move(s.estimate);
    r.rejected = std::move(s.rejected);
  } else {
    r.helmert = estimate_helmert(pairs, o.helmert);
  }
  const Similarity3& t = r.helmert.dst_from_src;
  r.model = model;
  for (auto& p : r.model.poses) p.centre = t * p.centre, p.world_from_cam = t.rotation * p.world_from_cam;
  for (auto& x : r.model.points) x = t * x;

  if (o.method == GeorefMethod::GcpBundle) {
    // The control targets join the adjustment as points with their surveyed coordinates as priors.
    BundleProblem& b = r.model;
    for (const auto& pp : pairs) {
      if (std::find(r.rejected.begin(), r.rejected.end(), pp.id) != r.rejected.end()) continue;
      const int index = static_cast<int>(b.points.size());
      b.points.push_back(t * pp.src);
      for (auto ob : seen.at(pp.id)) ob.point = index, b.observations.push_back(ob);
      b.point_priors.push_back({index, pp.dst, pp.dst_sigma});
    }
    b.centre_priors = o.centre_priors;
    BundleOptions bo = o.bundle;
    bo.fixed_images.clear();
    bundle_adjust(b, bo);
    // Optionally adjusted again with the images' a-posteriori sigma (one step of a variance-
    // component estimate, Forstner & Wrobel 2016 sec. 4.2.4): the images then hold the shape and
    // the priors the datum. Either way the datum's covariance is that of the adjustment as run
    // (datum_covariance's sandwich where the weights are not the a-posteriori ones).
    if (o.reweight_images)
      if (const auto first = datum_covariance(b, bo, model.points.size())) {
        bo.image_sigma_px = std::max(first->image_sigma_px, 0.01);  // exact synthetic marks: no weight beyond 0.01 px
        bundle_adjust(b, bo);
      }
    r.datum = datum_covariance(b, bo, model.points.size());
    r.image_sigma_px = bo.image_sigma_px;
    // The GCP points were only for the adjustment: the model keeps its own points.
    b.points.resize(model.points.size());
    std::erase_if(b.observations, [&](const Observation2D& ob) { return ob.point >= static_cast<int>(model.points.size()); });
    b.point_priors.clear();
  }

  // Every target (control and check) triangulated in the final model.
  for (const Gcp& g : gcps.points) {
    const auto it = seen.find(g.id);
    if (it == seen.end() || static_cast<int>(it->second.size()) < o.min_views) continue;
    const auto x = triangulate_views(r.model.camera, r.model.poses, it->second);
    if (!x) continue;
    GeorefTarget gt;
    gt.id = g.id, gt.role = g.role, gt.estimated = *x, gt.surveyed = g.position;
    gt.views = static_cast<int>(it->second.size());
    gt.reprojection_rmse_px = rmse_of(r.model.camera, r.model.poses, it->second, *x);
    gt.used = g.role == GcpRole::Control && std::find(r.rejected.begin(), r.rejected.end(), g.id) == r.rejected.end() &&
              std::any_of(pairs.begin(), pairs.end(), [&](const PointPair& p) { return p.id == g.id; });
    r.targets.push_back(gt);
  }
  return r;
}

}  // namespace pitlab::estimators
