#include "pitlab/estimators/reconstruction.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <set>
#include <spdlog/spdlog.h>

#include "pitlab/core/error.hpp"
#include "pitlab/estimators/helmert.hpp"
#include "pitlab/estimators/video.hpp"

namespace pitlab::estimators {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

std::vector<std::pair<int, int>> candidate_pairs(const std::vector<ImageInput>& images, const Camera& camera, const ReconstructionOptions& o) {
  const int n = static_cast<int>(images.size());
  const bool positioned = std::all_of(images.begin(), images.end(), [](const ImageInput& i) { return i.position.has_value(); });
  PairMode mode = o.pairs;
  if (mode == PairMode::Auto) mode = !positioned ? PairMode::Exhaustive : o.ground_height_m ? PairMode::Footprint : PairMode::Nearest;
  switch (mode) {
    case PairMode::Footprint: {
      if (!positioned || !o.ground_height_m)
        throw InputError({}, "footprint pairs need a position for every image and the ground height (--ground-height-m)");
      std::vector<Eigen::Vector3d> p;
      for (const auto& i : images) p.push_back(*i.position);
      return footprint_pairs(p, camera, *o.ground_height_m);
    }
    case PairMode::Nearest: {
      if (!positioned) throw InputError({}, "nearest-neighbour pairs need a position for every image (an image list with positions)");
      std::vector<Eigen::Vector3d> p;
      for (const auto& i : images) p.push_back(*i.position);
      return nearest_pairs(p, o.nearest, o.max_pair_distance_m);
    }
    case PairMode::Sequential: return sequential_pairs(n, o.sequential_window);
    case PairMode::Exhaustive:
    case PairMode::Auto: break;
  }
  return exhaustive_pairs(n);
}

}  // namespace

void sfm_components(Reconstruction& rec, const std::vector<Features>& feats, const std::vector<PairMatches>& verified,
                    const ReconstructionOptions& o, int min_track_length) {
  const std::size_t n = rec.images.size();
  const std::vector<ImageInput>& images = rec.images;
  const Camera& camera = rec.camera;
  const std::vector<int> counts(rec.features.begin(), rec.features.end());
  const bool priors = o.position_priors && rec.positions_frame.is_named() &&
                      std::all_of(images.begin(), images.end(), [](const ImageInput& i) { return i.position.has_value(); });
  if (priors) rec.prior_sigma_m = o.prior_sigma_m;
  std::vector<bool> free(n, true);
  for (;;) {
    std::vector<PairMatches> pairs;
    for (const auto& p : verified)
      if (free[static_cast<std::size_t>(p.i)] && free[static_cast<std::size_t>(p.j)]) pairs.push_back(p);
    if (pairs.empty()) break;
    auto t0 = std::chrono::steady_clock::now();
    const auto tracks = build_tracks(pairs, counts, min_track_length);
    if (rec.components.empty()) rec.tracks = static_cast<int>(tracks.size());
    rec.times.tracks_s += seconds_since(t0);
    t0 = std::chrono::steady_clock::now();
    std::vector<CentrePrior> centre_priors;
    if (priors)
      for (std::size_t i = 0; i < n; ++i)
        if (free[i]) centre_priors.push_back({static_cast<int>(i), *images[i].position, o.prior_sigma_m});
    SfmOptions so = o.sfm;
    so.progress = o.progress;
    SfmResult model = incremental_sfm(camera, feats, pairs, tracks, so, centre_priors);
    rec.times.sfm_s += seconds_since(t0);
    if (model.registered() < 2 || (!rec.components.empty() && model.registered() < o.min_component_images)) break;
    Component c;
    for (std::size_t i = 0; i < n; ++i)
      if (model.poses[i]) c.images.push_back(static_cast<int>(i)), free[i] = false;
    c.model = std::move(model);
    spdlog::info("component {}: {} images registered, {} points, reprojection RMSE {:.3f} px", rec.components.size() + 1, c.images.size(),
                 c.model.points.size(), c.model.reprojection_rmse_px);
    rec.components.push_back(std::move(c));
  }
  std::sort(rec.components.begin(), rec.components.end(),
            [](const Component& a, const Component& b) { return a.images.size() > b.images.size(); });
  for (std::size_t i = 0; i < n; ++i)
    if (free[i]) rec.unregistered.push_back(static_cast<int>(i));
}

Similarity3 model_from_positions(const Reconstruction& rec, const Component& c) {
  if (c.model.georeferenced) return {};
  std::vector<PointPair> pairs;
  for (int i : c.images)
    if (const auto& p = rec.images[static_cast<std::size_t>(i)].position)
      pairs.push_back({std::to_string(i), c.model.poses[static_cast<std::size_t>(i)]->centre, *p, Eigen::Vector3d::Zero(),
                       Eigen::Vector3d::Constant(1.0)});
  const std::string no_positions = "predicting targets in the model needs the images' GNSS positions (an image list with positions)";
  if (!rec.positions_frame.is_named()) throw InputError({}, no_positions);
  if (c.images.size() < 3)
    throw InputError({}, fmt::format("predicting targets needs a model of at least 3 images; the largest has {} of {}: the images did not "
                                     "connect (too little overlap or texture, or a lens far from the camera model it started from)",
                                     c.images.size(), rec.images.size()));
  if (pairs.size() < 3) throw InputError({}, no_positions);
  return estimate_helmert(pairs).dst_from_src.inverse();
}

std::vector<std::pair<int, int>> footprint_pairs(const std::vector<Eigen::Vector3d>& p, const Camera& c, double ground) {
  // Half diagonal of the footprint per metre of height: the image's half diagonal over the focal length.
  const double per_m = 0.5 * std::hypot(c.width_px / c.fx_px, c.height_px / c.fy_px);
  std::vector<std::pair<int, int>> out;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double ri = per_m * std::max(0.0, p[i].z() - ground), rj = per_m * std::max(0.0, p[j].z() - ground);
      if ((p[i] - p[j]).head<2>().norm() < ri + rj) out.emplace_back(static_cast<int>(i), static_cast<int>(j));
    }
  return out;
}

std::vector<std::pair<int, int>> nearest_pairs(const std::vector<Eigen::Vector3d>& p, int k, double max_distance_m) {
  std::set<std::pair<int, int>> out;
  const int n = static_cast<int>(p.size());
  for (int i = 0; i < n; ++i) {
    // Brute force: a flight has hundreds to a few thousand images, and this is not the cost.
    std::vector<std::pair<double, int>> d;
    for (int j = 0; j < n; ++j)
      if (j != i) d.emplace_back((p[static_cast<std::size_t>(i)] - p[static_cast<std::size_t>(j)]).head<2>().norm(), j);
    const std::size_t m = std::min<std::size_t>(d.size(), static_cast<std::size_t>(std::max(k, 0)));
    std::partial_sort(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(m), d.end());
    for (std::size_t q = 0; q < m; ++q)
      if (max_distance_m <= 0 || d[q].first < max_distance_m) out.emplace(std::min(i, d[q].second), std::max(i, d[q].second));
  }
  return {out.begin(), out.end()};
}

Reconstruction reconstruct(const std::vector<ImageInput>& images, const Frame& positions_frame, const Camera& camera,
                           const ReconstructionOptions& o) {
  if (images.size() < 2) throw InputError({}, fmt::format("a reconstruction needs at least 2 images, got {}", images.size()));
  if (const std::string p = camera.problem(); !p.empty()) throw InputError({}, "camera: " + p);
  Reconstruction rec;
  rec.images = images;
  rec.positions_frame = positions_frame;
  rec.camera = camera;
  const std::size_t n = images.size();

  // Features, in parallel over images (cached).
  auto t0 = std::chrono::steady_clock::now();
  std::vector<Features> feats(n);
  {
    Progress progress("features", n, o.progress);
    tbb::parallel_for(std::size_t{0}, n, [&](std::size_t i) {
      feats[i] = image_features(images[i].path, o.features, o.cache_dir);
      progress.advance();
    });
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (feats[i].width_px != camera.width_px || feats[i].height_px != camera.height_px)
      throw InputError({images[i].path.string()}, fmt::format("the image is {} x {} px but the camera is {} x {} px: the intrinsics do not fit",
                                                              feats[i].width_px, feats[i].height_px, camera.width_px, camera.height_px));
    rec.features.push_back(static_cast<int>(feats[i].xy.size()));
    rec.image_size.emplace_back(feats[i].width_px, feats[i].height_px);
  }
  rec.times.features_s = seconds_since(t0);

  // Pairs and matching, in parallel over pairs.
  t0 = std::chrono::steady_clock::now();
  const auto candidates = candidate_pairs(images, camera, o);
  rec.candidate_pairs = static_cast<int>(candidates.size());
  std::vector<PairMatches> matched(candidates.size());
  {
    Progress progress("pairs matched", candidates.size(), o.progress);
    tbb::parallel_for(std::size_t{0}, candidates.size(), [&](std::size_t k) {
      const auto [i, j] = candidates[k];
      matched[k] = match_pair(feats[static_cast<std::size_t>(i)], feats[static_cast<std::size_t>(j)], o.matching, camera, i, j);
      progress.advance();
    });
  }
  std::vector<PairMatches> verified;
  for (auto& m : matched)
    if (!m.matches.empty()) verified.push_back(std::move(m));
  rec.verified_pairs = static_cast<int>(verified.size());
  rec.times.matching_s = seconds_since(t0);
  spdlog::info("{} of {} candidate pairs verified", verified.size(), candidates.size());

  sfm_components(rec, feats, verified, o, 2);
  return rec;
}

Reconstruction reconstruct_video(const std::vector<ImageInput>& frames, const Frame& positions_frame, const Camera& camera,
                                 const ReconstructionOptions& o, const KltOptions& klt) {
  if (frames.size() < 3) throw InputError({}, fmt::format("a video reconstruction needs at least 3 frames, got {}", frames.size()));
  if (const std::string p = camera.problem(); !p.empty()) throw InputError({}, "camera: " + p);
  auto t0 = std::chrono::steady_clock::now();
  std::vector<std::filesystem::path> paths;
  for (const auto& f : frames) paths.push_back(f.path);
  KltOptions ko = klt;
  ko.progress = o.progress;
  VideoTracks v = track_video(paths, camera, ko);
  Reconstruction rec;
  rec.positions_frame = positions_frame;
  rec.camera = camera;
  for (std::size_t k = 0; k < v.keyframes.size(); ++k) {
    rec.images.push_back(frames[static_cast<std::size_t>(v.keyframes[k])]);
    rec.features.push_back(static_cast<int>(v.features[k].xy.size()));
    rec.image_size.emplace_back(camera.width_px, camera.height_px);
  }
  rec.candidate_pairs = static_cast<int>(v.pairs.size());
  std::vector<PairMatches> verified;
  for (auto& p : v.pairs)
    if (static_cast<int>(p.matches.size()) >= o.matching.min_inliers) verified.push_back(std::move(p));
  rec.verified_pairs = static_cast<int>(verified.size());
  rec.times.matching_s = seconds_since(t0);
  spdlog::info("{} keyframes of {} frames, {} linked", v.keyframes.size(), frames.size(), verified.size());
  // Tracks through >= 3 keyframes only (seed 003).
  sfm_components(rec, v.features, verified, o, 3);
  return rec;
}

}  // namespace pitlab::estimators
