#include "pitlab/estimators/sfm.hpp"

#include <opencv2/calib3d.hpp>

#include <algorithm>
#include <cmath>
#include <map>

namespace pitlab::estimators {

int SfmResult::registered() const {
  return static_cast<int>(std::count_if(poses.begin(), poses.end(), [](const auto& p) { return p.has_value(); }));
}

SfmResult incremental_sfm(const Camera& cam, const std::vector<Features>& feats, const std::vector<PairMatches>& pairs,
                          const std::vector<Track>& tracks, const SfmOptions& o) {
  const int n = static_cast<int>(feats.size());
  SfmResult r;
  r.poses.assign(static_cast<std::size_t>(n), std::nullopt);
  // (image, feature) -> track.
  std::map<std::pair<int, int>, int> track_of;
  for (std::size_t t = 0; t < tracks.size(); ++t)
    for (const auto& obs : tracks[t]) track_of[obs] = static_cast<int>(t);
  std::vector<int> point_of_track(tracks.size(), -1);

  // Initial pair: the most triangulated points among pairs with a wide enough angle.
  std::vector<const PairMatches*> by_size;
  for (const auto& p : pairs)
    if (!p.matches.empty()) by_size.push_back(&p);
  std::sort(by_size.begin(), by_size.end(), [](auto* a, auto* b) { return a->matches.size() > b->matches.size(); });
  std::optional<TwoViewModel> best;
  const PairMatches* init = nullptr;
  for (std::size_t k = 0; k < std::min<std::size_t>(by_size.size(), 15); ++k) {
    const PairMatches& p = *by_size[k];
    auto m = two_view_model(cam, feats[static_cast<std::size_t>(p.i)], feats[static_cast<std::size_t>(p.j)], p, o.checks);
    if (m && m->median_angle_deg >= o.min_init_angle_deg && (!best || m->points.size() > best->points.size())) best = m, init = &p;
  }
  if (!best) return r;
  r.poses[static_cast<std::size_t>(init->i)] = best->a;
  r.poses[static_cast<std::size_t>(init->j)] = best->b;
  r.order = {init->i, init->j};
  auto add_point = [&](int track, const Eigen::Vector3d& x) {
    point_of_track[static_cast<std::size_t>(track)] = static_cast<int>(r.points.size());
    r.points.push_back(x);
    r.point_track.push_back(track);
  };
  for (std::size_t k = 0; k < best->points.size(); ++k) {
    const auto it = track_of.find({init->i, best->matches[k].first});
    if (it != track_of.end() && point_of_track[static_cast<std::size_t>(it->second)] < 0) add_point(it->second, best->points[k]);
  }
  const cv::Matx33d K(cam.fx_px, 0, cam.cx_px, 0, cam.fy_px, cam.cy_px, 0, 0, 1);
  const cv::Matx<double, 1, 5> dist(cam.distortion.k1, cam.distortion.k2, cam.distortion.p1, cam.distortion.p2, cam.distortion.k3);

  auto observations = [&]() {
    std::vector<Observation2D> obs;
    for (std::size_t p = 0; p < r.points.size(); ++p)
      for (const auto& [img, f] : tracks[static_cast<std::size_t>(r.point_track[p])])
        if (r.poses[static_cast<std::size_t>(img)])
          obs.push_back({img, static_cast<int>(p), feats[static_cast<std::size_t>(img)].xy[static_cast<std::size_t>(f)].cast<double>()});
    return obs;
  };
  auto adjust = [&]() {
    BundleProblem bp;
    bp.camera = cam;
    std::vector<int> index(static_cast<std::size_t>(n), -1);
    for (int i = 0; i < n; ++i)
      if (r.poses[static_cast<std::size_t>(i)]) index[static_cast<std::size_t>(i)] = static_cast<int>(bp.poses.size()), bp.poses.push_back(*r.poses[static_cast<std::size_t>(i)]);
    bp.points = r.points;
    for (auto ob : observations()) {
      ob.image = index[static_cast<std::size_t>(ob.image)];
      bp.observations.push_back(ob);
    }
    BundleOptions bo = o.bundle;
    bo.fixed_images = {index[static_cast<std::size_t>(init->i)], index[static_cast<std::size_t>(init->j)]};  // frame and scale
    bundle_adjust(bp, bo);
    for (int i = 0; i < n; ++i)
      if (index[static_cast<std::size_t>(i)] >= 0) r.poses[static_cast<std::size_t>(i)] = bp.poses[static_cast<std::size_t>(index[static_cast<std::size_t>(i)])];
    r.points = bp.points;
  };

  std::vector<int> failures(static_cast<std::size_t>(n), 0);
  for (int since_ba = 0;;) {
    // The unregistered image that sees the most reconstructed points.
    int next = -1;
    std::size_t most = 0;
    for (int i = 0; i < n; ++i) {
      // An image that failed is retried only once more points exist (after two failures, never).
      if (r.poses[static_cast<std::size_t>(i)] || failures[static_cast<std::size_t>(i)] >= 2) continue;
      std::size_t seen = 0;
      for (std::size_t f = 0; f < feats[static_cast<std::size_t>(i)].xy.size(); ++f) {
        const auto it = track_of.find({i, static_cast<int>(f)});
        seen += it != track_of.end() && point_of_track[static_cast<std::size_t>(it->second)] >= 0;
      }
      if (seen > most) most = seen, next = i;
    }
    if (next < 0 || static_cast<int>(most) < o.min_pnp_inliers) break;
    std::vector<cv::Point3d> world;
    std::vector<cv::Point2d> image;
    for (std::size_t f = 0; f < feats[static_cast<std::size_t>(next)].xy.size(); ++f) {
      const auto it = track_of.find({next, static_cast<int>(f)});
      if (it == track_of.end() || point_of_track[static_cast<std::size_t>(it->second)] < 0) continue;
      const Eigen::Vector3d& x = r.points[static_cast<std::size_t>(point_of_track[static_cast<std::size_t>(it->second)])];
      world.emplace_back(x.x(), x.y(), x.z());
      image.emplace_back(feats[static_cast<std::size_t>(next)].xy[f].x(), feats[static_cast<std::size_t>(next)].xy[f].y());
    }
    cv::Mat rvec, tvec;
    std::vector<int> inliers;
    const bool ok = cv::solvePnPRansac(world, image, K, dist, rvec, tvec, false, 200, static_cast<float>(o.pnp_px), 0.999, inliers,
                                       cv::SOLVEPNP_EPNP);
    if (!ok || static_cast<int>(inliers.size()) < o.min_pnp_inliers) {
      ++failures[static_cast<std::size_t>(next)];
      continue;
    }
    cv::Mat rm;
    cv::Rodrigues(rvec, rm);
    Eigen::Matrix3d R;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) R(a, b) = rm.at<double>(a, b);
    Pose pose;
    pose.world_from_cam = R.transpose();
    pose.centre = -R.transpose() * Eigen::Vector3d(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2));
    r.poses[static_cast<std::size_t>(next)] = pose;
    r.order.push_back(next);
    // New points: tracks seen here and in an earlier registered image, not yet triangulated.
    for (std::size_t f = 0; f < feats[static_cast<std::size_t>(next)].xy.size(); ++f) {
      const auto it = track_of.find({next, static_cast<int>(f)});
      if (it == track_of.end() || point_of_track[static_cast<std::size_t>(it->second)] >= 0) continue;
      for (const auto& [img, g] : tracks[static_cast<std::size_t>(it->second)]) {
        if (img == next || !r.poses[static_cast<std::size_t>(img)]) continue;
        const auto x = triangulate(cam, *r.poses[static_cast<std::size_t>(img)], pose,
                                   feats[static_cast<std::size_t>(img)].xy[static_cast<std::size_t>(g)].cast<double>(),
                                   feats[static_cast<std::size_t>(next)].xy[f].cast<double>(), o.checks);
        if (x) {
          add_point(it->second, *x);
          break;
        }
      }
    }
    if (++since_ba >= o.bundle_every) adjust(), since_ba = 0;
  }
  adjust();
  // Keep the observations that fit.
  r.observations.clear();
  double sum = 0.0;
  for (const auto& ob : observations()) {
    const auto px = cam.project(r.poses[static_cast<std::size_t>(ob.image)]->cam_from_world_point(r.points[static_cast<std::size_t>(ob.point)]));
    if (!px || (*px - ob.pixel).norm() > o.max_reprojection_px) continue;
    r.observations.push_back(ob);
    sum += (*px - ob.pixel).squaredNorm();
  }
  r.reprojection_rmse_px = r.observations.empty() ? 0.0 : std::sqrt(sum / static_cast<double>(r.observations.size()));
  return r;
}

}  // namespace pitlab::estimators
