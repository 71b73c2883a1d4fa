#include "pitlab/estimators/sfm.hpp"

#include <opencv2/calib3d.hpp>

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <limits>
#include <spdlog/spdlog.h>

#include "pitlab/core/error.hpp"
#include "pitlab/estimators/helmert.hpp"

namespace pitlab::estimators {
namespace {

template <class V>
auto& at(V& v, int i) {
  return v[static_cast<std::size_t>(i)];
}

// One incremental reconstruction: the state the loop grows, and its steps.
class Incremental {
 public:
  Incremental(const Camera& cam, const std::vector<Features>& feats, const std::vector<Track>& tracks, const SfmOptions& o,
              const std::vector<CentrePrior>& priors)
      : cam_(cam), feats_(feats), tracks_(tracks), o_(o), n_(static_cast<int>(feats.size())) {
    poses_.assign(feats.size(), std::nullopt);
    prior_.assign(feats.size(), std::nullopt);
    for (const auto& p : priors)
      if (p.image >= 0 && p.image < n_) at(prior_, p.image) = p;
    track_at_.resize(feats.size());
    rejected_.resize(feats.size());
    for (std::size_t i = 0; i < feats.size(); ++i) {
      track_at_[i].assign(feats[i].xy.size(), -1);
      rejected_[i].assign(feats[i].xy.size(), 0);
    }
    for (std::size_t t = 0; t < tracks.size(); ++t)
      for (const auto& [img, f] : tracks[t]) at(at(track_at_, img), f) = static_cast<int>(t);
    point_of_track_.assign(tracks.size(), -1);
    retries_.assign(tracks.size(), 0);
  }

  bool initialise(const std::vector<PairMatches>& pairs) {
    // Initial pair: the most triangulated points among the pairs with most matches and a wide
    // enough intersection angle.
    std::vector<const PairMatches*> by_size;
    for (const auto& p : pairs)
      if (!p.matches.empty()) by_size.push_back(&p);
    std::sort(by_size.begin(), by_size.end(), [](auto* a, auto* b) { return a->matches.size() > b->matches.size(); });
    std::optional<TwoViewModel> best;
    for (std::size_t k = 0; k < std::min<std::size_t>(by_size.size(), 15); ++k) {
      const PairMatches& p = *by_size[k];
      auto m = two_view_model(cam_, at(feats_, p.i), at(feats_, p.j), p, o_.checks);
      if (m && m->median_angle_deg >= o_.min_init_angle_deg && (!best || m->points.size() > best->points.size()))
        best = std::move(m), init_ = {p.i, p.j};
    }
    if (!best) return false;
    at(poses_, init_.first) = best->a;
    at(poses_, init_.second) = best->b;
    order_ = {init_.first, init_.second};
    for (std::size_t k = 0; k < best->points.size(); ++k) {
      const int t = at(at(track_at_, init_.first), best->matches[k].first);
      if (t >= 0 && at(point_of_track_, t) < 0) add_point(t, best->points[k]);
    }
    return true;
  }

  // The unregistered image that sees most reconstructed points; -1 when none sees enough.
  int next_image() const {
    int next = -1;
    int most = 0;
    for (int i = 0; i < n_; ++i) {
      // An image that failed is retried once more points exist (after two failures, never).
      if (at(poses_, i) || at(failures_, i) >= 2) continue;
      const int seen = visible_points(i);
      if (seen > most) most = seen, next = i;
    }
    return most >= o_.min_pnp_inliers ? next : -1;
  }

  bool register_image(int image) {
    std::vector<cv::Point3d> world;
    std::vector<cv::Point2d> pixels;
    for (std::size_t f = 0; f < at(feats_, image).xy.size(); ++f) {
      const int t = at(track_at_, image)[f];
      if (t < 0 || at(point_of_track_, t) < 0) continue;
      const Eigen::Vector3d& x = at(points_, at(point_of_track_, t));
      world.emplace_back(x.x(), x.y(), x.z());
      pixels.emplace_back(at(feats_, image).xy[f].x(), at(feats_, image).xy[f].y());
    }
    const cv::Matx33d K(cam_.fx_px, 0, cam_.cx_px, 0, cam_.fy_px, cam_.cy_px, 0, 0, 1);
    const cv::Matx<double, 1, 5> dist(cam_.distortion.k1, cam_.distortion.k2, cam_.distortion.p1, cam_.distortion.p2, cam_.distortion.k3);
    cv::Mat rvec, tvec;
    std::vector<int> inliers;
    cv::theRNG().state = 0x2545F4914F6CDD1DULL ^ static_cast<std::uint64_t>(image);  // per-thread RNG: seeded per call (reproducible)
    const double pnp_px = o_.bundle.refine_radial ? std::max(o_.pnp_px, o_.pnp_px_self_calibrating) : o_.pnp_px;
    const bool ok = world.size() >= 6 && cv::solvePnPRansac(world, pixels, K, dist, rvec, tvec, false, 200, static_cast<float>(pnp_px),
                                                            0.999, inliers, cv::SOLVEPNP_EPNP);
    if (!ok || static_cast<int>(inliers.size()) < o_.min_pnp_inliers) {
      ++at(failures_, image);
      return false;
    }
    // The minimal-sample pose refined on all inliers (Levenberg-Marquardt), before it triangulates.
    std::vector<cv::Point3d> wi;
    std::vector<cv::Point2d> pi;
    for (int k : inliers) wi.push_back(world[static_cast<std::size_t>(k)]), pi.push_back(pixels[static_cast<std::size_t>(k)]);
    cv::solvePnPRefineLM(wi, pi, K, dist, rvec, tvec);
    cv::Mat rm;
    cv::Rodrigues(rvec, rm);
    Eigen::Matrix3d R;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) R(a, b) = rm.at<double>(a, b);
    Pose pose;
    pose.world_from_cam = R.transpose();
    pose.centre = -R.transpose() * Eigen::Vector3d(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2));
    at(poses_, image) = pose;
    order_.push_back(image);
    for (std::size_t f = 0; f < at(feats_, image).xy.size(); ++f) {
      const int t = at(track_at_, image)[f];
      if (t >= 0 && at(point_of_track_, t) < 0) triangulate_track(t);
    }
    return true;
  }

  // Bundle adjustment of everything registered, then outlier removal, georeferencing once the
  // priors allow it, and re-triangulation.
  void adjust() {
    run_bundle();
    filter_observations();
    if (!georeferenced_ && georeference()) {
      run_bundle();
      filter_observations();
    }
    for (std::size_t t = 0; t < tracks_.size(); ++t)
      if (point_of_track_[t] < 0) triangulate_track(static_cast<int>(t));
  }

  SfmResult result() {
    SfmResult r;
    r.camera = cam_;
    r.poses = poses_;
    r.order = order_;
    r.georeferenced = georeferenced_;
    r.bundle_adjustments = adjustments_, r.bundle_iterations = iterations_;
    // Only points that still have two good observations, renumbered.
    std::vector<int> index(points_.size(), -1);
    const auto obs = observations();
    std::vector<int> count(points_.size(), 0);
    for (const auto& ob : obs) ++at(count, ob.point);
    for (std::size_t p = 0; p < points_.size(); ++p)
      if (count[p] >= 2) index[p] = static_cast<int>(r.points.size()), r.points.push_back(points_[p]), r.point_track.push_back(point_track_[p]);
    double sum = 0.0;
    for (auto ob : obs) {
      if (at(index, ob.point) < 0) continue;
      sum += (*cam_.project(at(poses_, ob.image)->cam_from_world_point(at(points_, ob.point))) - ob.pixel).squaredNorm();
      ob.point = at(index, ob.point);
      r.observations.push_back(ob);
    }
    r.reprojection_rmse_px = r.observations.empty() ? 0.0 : std::sqrt(sum / static_cast<double>(r.observations.size()));
    return r;
  }

  int registered() const { return static_cast<int>(order_.size()); }

 private:
  int visible_points(int image) const {
    int seen = 0;
    for (int t : at(track_at_, image)) seen += t >= 0 && at(point_of_track_, t) >= 0;
    return seen;
  }

  void add_point(int track, const Eigen::Vector3d& x) {
    at(point_of_track_, track) = static_cast<int>(points_.size());
    points_.push_back(x);
    point_track_.push_back(track);
  }

  // Observations of the living points in registered images, less the rejected ones.
  std::vector<Observation2D> observations() const {
    std::vector<Observation2D> obs;
    for (std::size_t t = 0; t < tracks_.size(); ++t) {
      const int p = point_of_track_[t];
      if (p < 0) continue;
      for (const auto& [img, f] : tracks_[t])
        if (at(poses_, img) && !at(at(rejected_, img), f)) obs.push_back({img, p, at(feats_, img).xy[static_cast<std::size_t>(f)].cast<double>()});
    }
    return obs;
  }

  // A point for a track from the pair of its registered, unrejected observations whose rays meet
  // at the widest angle; observations it does not reproject into within the threshold are
  // rejected. A track gets two tries (its point may be dropped by the outlier filter once).
  void triangulate_track(int t) {
    if (at(retries_, t) >= 2) return;
    std::vector<std::pair<int, int>> seen;
    for (const auto& ob : at(tracks_, t))
      if (at(poses_, ob.first) && !at(at(rejected_, ob.first), ob.second)) seen.push_back(ob);
    if (seen.size() < 2) return;
    ++at(retries_, t);
    const std::size_t m = std::min<std::size_t>(seen.size(), 8);
    std::optional<Eigen::Vector3d> best;
    double best_cos = 2.0;
    for (std::size_t a = 0; a < m; ++a)
      for (std::size_t b = a + 1; b < m; ++b) {
        const Pose& pa = *at(poses_, seen[a].first);
        const Pose& pb = *at(poses_, seen[b].first);
        const auto x = triangulate(cam_, pa, pb, pixel(seen[a]), pixel(seen[b]), o_.checks);
        if (!x) continue;
        const double c = (*x - pa.centre).normalized().dot((*x - pb.centre).normalized());
        if (c < best_cos) best_cos = c, best = x;
      }
    if (!best) return;
    int kept = 0;
    for (const auto& ob : seen) {
      const auto px = cam_.project(at(poses_, ob.first)->cam_from_world_point(*best));
      if (px && (*px - pixel(ob)).norm() <= o_.max_reprojection_px) ++kept;
      else at(at(rejected_, ob.first), ob.second) = 1;
    }
    if (kept >= 2) add_point(t, *best);
  }

  Eigen::Vector2d pixel(const std::pair<int, int>& ob) const { return at(feats_, ob.first).xy[static_cast<std::size_t>(ob.second)].cast<double>(); }

  void run_bundle() {
    BundleProblem bp;
    bp.camera = cam_;
    std::vector<int> index(poses_.size(), -1);
    for (int i = 0; i < n_; ++i)
      if (at(poses_, i)) at(index, i) = static_cast<int>(bp.poses.size()), bp.poses.push_back(*at(poses_, i));
    bp.points = points_;
    for (auto ob : observations()) {
      ob.image = at(index, ob.image);
      bp.observations.push_back(ob);
    }
    BundleOptions bo = o_.bundle;
    if (georeferenced_) {
      bo.fixed_images.clear();
      for (int i = 0; i < n_; ++i)
        if (at(poses_, i) && at(prior_, i)) {
          CentrePrior p = *at(prior_, i);
          p.image = at(index, i);
          bp.centre_priors.push_back(p);
        }
    } else {
      bo.fixed_images = {at(index, init_.first)}, bo.scale_image = at(index, init_.second);  // frame and scale
    }
    const BundleReport rep = bundle_adjust(bp, bo);
    ++adjustments_, iterations_ += rep.iterations;
    spdlog::info("bundle adjustment {}: {} images, {} points, {} observations, {} iterations, RMSE {:.3f} -> {:.3f} px", adjustments_,
                  bp.poses.size(), bp.points.size(), bp.observations.size(), rep.iterations, rep.initial_rmse_px, rep.final_rmse_px);
    for (int i = 0; i < n_; ++i)
      if (at(index, i) >= 0) at(poses_, i) = bp.poses[static_cast<std::size_t>(at(index, i))];
    points_ = bp.points;
    cam_ = bp.camera;
  }

  // Observations reprojecting worse than the threshold are rejected; a point left with fewer than
  // two observations, or whose rays now meet at less than the triangulation angle (a bundle
  // adjustment can slide a weakly observed point far along its nearly parallel rays: COLMAP's
  // filter_min_tri_angle), is removed from the model (its track may be triangulated again).
  void filter_observations() {
    std::vector<int> count(points_.size(), 0);
    const auto obs = observations();
    std::vector<std::vector<int>> seen_from(points_.size());
    for (const auto& ob : obs) at(seen_from, ob.point).push_back(ob.image);
    const double min_cos = std::cos(o_.checks.min_angle_deg * std::numbers::pi / 180.0);
    std::vector<char> narrow(points_.size(), 0);
    for (std::size_t p = 0; p < points_.size(); ++p) {
      const auto& v = seen_from[p];
      const std::size_t m = std::min<std::size_t>(v.size(), 8);
      bool wide = false;
      for (std::size_t a = 0; a < m && !wide; ++a)
        for (std::size_t b = a + 1; b < m && !wide; ++b)
          wide = (points_[p] - at(poses_, v[a])->centre).normalized().dot((points_[p] - at(poses_, v[b])->centre).normalized()) <= min_cos;
      narrow[p] = !wide;
    }
    for (const auto& ob : obs) {
      if (narrow[static_cast<std::size_t>(ob.point)]) continue;
      const auto px = cam_.project(at(poses_, ob.image)->cam_from_world_point(at(points_, ob.point)));
      if (!px || (*px - ob.pixel).norm() > o_.max_reprojection_px) {
        const int t = at(point_track_, ob.point);
        for (const auto& [img, f] : at(tracks_, t))
          if (img == ob.image) at(at(rejected_, img), f) = 1;
      } else {
        ++at(count, ob.point);
      }
    }
    for (std::size_t p = 0; p < points_.size(); ++p)
      if (count[p] < 2 && at(point_of_track_, point_track_[p]) == static_cast<int>(p)) at(point_of_track_, point_track_[p]) = -1;
  }

  // Moves the model onto the centre priors when the registered images with priors span a plane.
  bool georeference() {
    std::vector<PointPair> pairs;
    for (int i = 0; i < n_; ++i)
      if (at(poses_, i) && at(prior_, i))
        pairs.push_back({std::to_string(i), at(poses_, i)->centre, at(prior_, i)->centre, Eigen::Vector3d::Zero(), at(prior_, i)->sigma_m});
    if (pairs.size() < 4) return false;
    Eigen::MatrixXd d(static_cast<Eigen::Index>(pairs.size()), 3);
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& p : pairs) mean += p.dst / static_cast<double>(pairs.size());
    for (std::size_t k = 0; k < pairs.size(); ++k) d.row(static_cast<Eigen::Index>(k)) = (pairs[k].dst - mean).transpose();
    const Eigen::Vector3d sv = Eigen::JacobiSVD<Eigen::MatrixXd>(d).singularValues();
    // Across the main axis the centres must spread by 10 sigma and a tenth of their length.
    const double sigma = pairs.front().dst_sigma.head<2>().maxCoeff();
    if (sv(1) / std::sqrt(static_cast<double>(pairs.size())) < std::max(10 * sigma, 0.1 * sv(0) / std::sqrt(static_cast<double>(pairs.size()))))
      return false;
    Similarity3 t;
    try {
      t = pairs.size() >= 5 ? snoop_blunders(pairs).estimate.dst_from_src : estimate_helmert(pairs).dst_from_src;
    } catch (const InputError&) {
      return false;
    }
    for (auto& p : poses_)
      if (p) p->centre = t * p->centre, p->world_from_cam = t.rotation * p->world_from_cam;
    for (auto& x : points_) x = t * x;
    georeferenced_ = true;
    spdlog::debug("model moved onto {} centre priors (scale {:.4f})", pairs.size(), t.scale);
    return true;
  }

  Camera cam_;
  const std::vector<Features>& feats_;
  const std::vector<Track>& tracks_;
  const SfmOptions& o_;
  const int n_;
  std::vector<std::optional<Pose>> poses_;
  std::vector<std::optional<CentrePrior>> prior_;
  std::vector<std::vector<int>> track_at_;      // [image][feature] -> track or -1
  std::vector<std::vector<char>> rejected_;     // [image][feature]: observation rejected
  std::vector<int> point_of_track_, retries_;   // per track
  std::vector<Eigen::Vector3d> points_;
  std::vector<int> point_track_;
  std::vector<int> order_;
  std::vector<int> failures_ = std::vector<int>(feats_.size(), 0);
  std::pair<int, int> init_{-1, -1};
  bool georeferenced_ = false;
  int adjustments_ = 0, iterations_ = 0;
};

}  // namespace

int SfmResult::registered() const {
  return static_cast<int>(std::count_if(poses.begin(), poses.end(), [](const auto& p) { return p.has_value(); }));
}

std::vector<double> SfmResult::image_rmse_px() const {
  std::vector<double> sum(poses.size(), 0.0);
  const std::vector<int> n = image_observations();
  for (const auto& ob : observations)
    sum[static_cast<std::size_t>(ob.image)] +=
        (*camera.project(poses[static_cast<std::size_t>(ob.image)]->cam_from_world_point(points[static_cast<std::size_t>(ob.point)])) - ob.pixel)
            .squaredNorm();
  for (std::size_t i = 0; i < sum.size(); ++i) sum[i] = n[i] ? std::sqrt(sum[i] / n[i]) : std::numeric_limits<double>::quiet_NaN();
  return sum;
}

std::vector<int> SfmResult::image_observations() const {
  std::vector<int> n(poses.size(), 0);
  for (const auto& ob : observations) ++n[static_cast<std::size_t>(ob.image)];
  return n;
}

std::vector<int> SfmResult::track_lengths() const {
  std::vector<int> n(points.size(), 0);
  for (const auto& ob : observations) ++n[static_cast<std::size_t>(ob.point)];
  return n;
}

SfmResult incremental_sfm(const Camera& camera, const std::vector<Features>& features, const std::vector<PairMatches>& pairs,
                          const std::vector<Track>& tracks, const SfmOptions& options, const std::vector<CentrePrior>& priors) {
  Incremental model(camera, features, tracks, options, priors);
  if (!model.initialise(pairs)) {
    SfmResult r;
    r.camera = camera;
    r.poses.assign(features.size(), std::nullopt);
    return r;
  }
  Progress progress("images registered", features.size(), options.progress);
  progress.advance(2);
  for (int since = 0;;) {
    const int next = model.next_image();
    if (next < 0) break;
    if (!model.register_image(next)) continue;
    progress.advance();
    if (++since >= options.bundle_every) model.adjust(), since = 0;
  }
  model.adjust();
  progress.finish();
  return model.result();
}

}  // namespace pitlab::estimators
