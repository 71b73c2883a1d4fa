// Incremental SfM on synthetic tracks: 12 nadir cameras in two lines at 50 m over 600 points of
// pit-like relief, 0.5 px noise and 5 % wrong matches. Every image must register; after a
// similarity onto the true camera centres (the model's frame and scale are arbitrary) the centres
// agree within 10 cm (0.5 px at 50 m is 3 cm per ray; the strip's scale and tilt drift add to it:
// measured 6 cm), and the kept observations reproject within the noise (0.707 px per observation).
#include <random>

#include "../core/test_util.hpp"
#include "synthetic_block.hpp"
#include "pitlab/estimators/helmert.hpp"
#include "pitlab/estimators/reconstruction.hpp"
#include "pitlab/estimators/sfm.hpp"

namespace pitlab::estimators {
namespace {

// The block's features seen through `seen_by` (0.5 px noise, 5 % wrong matches), its pairs
// verified as after descriptor matching through `assumed` (the camera the survey believes in),
// and the tracks.
struct SyntheticBlock {
  std::vector<Features> feats;
  std::vector<PairMatches> pairs;
  std::vector<Track> tracks;
};
SyntheticBlock synthetic_block(const Camera& seen_by, const Camera& assumed, const std::vector<Pose>& truth) {
  constexpr int points = 600;
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, 0.5);
  std::uniform_real_distribution<double> ux(-25, 45), uy(-25, 35), uz(-12, 12), u01(0, 1), upx(0, 640);
  SyntheticBlock b;
  auto& feats = b.feats;
  feats.resize(truth.size());
  std::vector<std::vector<int>> feature_of(points, std::vector<int>(truth.size(), -1));
  for (int pt = 0; pt < points; ++pt) {
    const Eigen::Vector3d x = test::draws(ux, uy, uz, rng);
    for (std::size_t im = 0; im < truth.size(); ++im) {
      const auto px = seen_by.project(truth[im].cam_from_world_point(x));
      if (!px || !seen_by.in_image(*px)) continue;
      feature_of[static_cast<std::size_t>(pt)][im] = static_cast<int>(feats[im].xy.size());
      feats[im].xy.push_back((*px + test::draws(noise, noise, rng)).cast<float>());
    }
  }
  for (const auto& [i, j] : exhaustive_pairs(static_cast<int>(truth.size()))) {
    PairMatches p;
    p.i = i, p.j = j;
    for (int pt = 0; pt < points; ++pt) {
      const int a = feature_of[static_cast<std::size_t>(pt)][static_cast<std::size_t>(i)], b = feature_of[static_cast<std::size_t>(pt)][static_cast<std::size_t>(j)];
      if (a < 0 || b < 0) continue;
      // 5 % wrong matches: paired with a random feature of image j.
      const int bb = u01(rng) < 0.05 ? static_cast<int>(upx(rng) / 640 * (feats[static_cast<std::size_t>(j)].xy.size() - 1)) : b;
      p.matches.emplace_back(a, bb);
    }
    // Geometric verification removes the wrong matches as it would after descriptor matching.
    PairMatches v = verify_matches(feats[static_cast<std::size_t>(i)], feats[static_cast<std::size_t>(j)], p.matches, MatchOptions{}, assumed, i, j);
    if (!v.matches.empty()) b.pairs.push_back(v);
  }
  std::vector<int> counts;
  for (const auto& f : feats) counts.push_back(static_cast<int>(f.xy.size()));
  b.tracks = build_tracks(b.pairs, counts, 2);
  return b;
}

TEST(Sfm, RegistersEveryImageOfASyntheticBlock) {
  const Camera cam = test::pinhole(640, 480, 800);
  const std::vector<Pose> truth = test::nadir_lines(2, 6, 8.0, 14.0, 50.0);
  const SyntheticBlock b = synthetic_block(cam, cam, truth);
  const auto& [feats, pairs, tracks] = b;
  const SfmResult r = incremental_sfm(cam, feats, pairs, tracks);
  ASSERT_EQ(r.registered(), 12);
  EXPECT_LT(r.reprojection_rmse_px, 0.8);
  std::vector<PointPair> centres;
  for (std::size_t i = 0; i < truth.size(); ++i)
    centres.push_back({std::to_string(i), r.poses[i]->centre, truth[i].centre, Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(1.0)});
  const HelmertResult h = estimate_helmert(centres);
  double sum = 0.0;
  for (const auto& v : h.residuals) sum += v.residual_m.squaredNorm();
  EXPECT_LT(std::sqrt(sum / 12), 0.1);
  EXPECT_GT(r.points.size(), 300u);
}

// Self-calibration from a nominal lens: the images taken through k1 -0.12, k2 0.1 at f 500 px
// (a Phantom-class lens: 14 px at the corners, 10 px at the edges' middles) and reconstructed
// from the distortion-free nominal camera with the radial terms refined: every image registers,
// the adjustments recover k1 (within 0.02, the share k2 can take of the radial profile over this
// frame; measured -0.118) and the observations reproject within the noise. This synthetic block
// registers with PnP at 4 px too (its initial pair sees points over the whole frame, so the first
// adjustment finds k1); the rendered pit at 547 px did not (docs/reconstruction.md), which is
// what pnp_px_self_calibrating is for.
TEST(Sfm, SelfCalibratingFromANominalLensRegistersEveryImage) {
  Camera lens = test::pinhole(640, 480, 500);
  lens.distortion.k1 = -0.12, lens.distortion.k2 = 0.1;
  const Camera nominal = test::pinhole(640, 480, 500);
  const std::vector<Pose> truth = test::nadir_lines(2, 6, 8.0, 14.0, 50.0);
  const SyntheticBlock b = synthetic_block(lens, nominal, truth);
  SfmOptions o;
  o.bundle.refine_radial = true;
  const SfmResult r = incremental_sfm(nominal, b.feats, b.pairs, b.tracks, o);
  EXPECT_EQ(r.registered(), 12);
  EXPECT_NEAR(r.camera.distortion.k1, -0.12, 0.02);
  EXPECT_LT(r.reprojection_rmse_px, 0.8);
}

}  // namespace
}  // namespace pitlab::estimators

namespace pitlab::estimators {
namespace {

// A block that breaks apart is reported, not cut to its largest part: two groups of nadir images
// (8 and 5) over separate ground, with no match between them, give two components with exactly
// those images, and an image with no verified pair is listed as unregistered.
TEST(SfmComponents, TwoDisjointBlocksGiveTwoComponents) {
  std::mt19937_64 rng(21);
  std::normal_distribution<double> noise(0.0, 0.3);
  const Camera cam = test::pinhole(640, 480, 800);
  std::vector<Pose> poses;
  std::vector<int> group;
  for (int g = 0; g < 2; ++g)
    for (int k = 0; k < (g == 0 ? 8 : 5); ++k) {
      Pose p;
      p.world_from_cam << 1, 0, 0, 0, -1, 0, 0, 0, -1;
      p.centre = {g * 1000.0 + (k % 4) * 8.0, (k / 4) * 14.0, 50.0};
      poses.push_back(p), group.push_back(g);
    }
  Pose lonely;  // sees ground nobody else sees
  lonely.world_from_cam = poses[0].world_from_cam, lonely.centre = {-3000, 0, 50};
  poses.push_back(lonely), group.push_back(2);
  std::vector<Features> feats(poses.size());
  std::vector<std::vector<int>> feature_of;
  for (int g = 0; g < 3; ++g) {
    std::uniform_real_distribution<double> ux(g == 2 ? -3030 : g * 1000.0 - 25, g == 2 ? -2970 : g * 1000.0 + 45), uy(-25, 35), uz(-12, 12);
    for (int pt = 0; pt < 500; ++pt) {
      const Eigen::Vector3d x = test::draws(ux, uy, uz, rng);
      std::vector<int> ids(poses.size(), -1);
      for (std::size_t im = 0; im < poses.size(); ++im) {
        const auto px = cam.project(poses[im].cam_from_world_point(x));
        if (!px || !cam.in_image(*px)) continue;
        ids[im] = static_cast<int>(feats[im].xy.size());
        feats[im].xy.push_back((*px + test::draws(noise, noise, rng)).cast<float>());
      }
      feature_of.push_back(ids);
    }
  }
  std::vector<PairMatches> pairs;
  for (const auto& [i, j] : exhaustive_pairs(static_cast<int>(poses.size()))) {
    PairMatches p;
    p.i = i, p.j = j;
    for (const auto& ids : feature_of)
      if (ids[static_cast<std::size_t>(i)] >= 0 && ids[static_cast<std::size_t>(j)] >= 0)
        p.matches.emplace_back(ids[static_cast<std::size_t>(i)], ids[static_cast<std::size_t>(j)]);
    if (p.matches.size() >= 30) pairs.push_back(p);
  }
  Reconstruction rec;
  rec.camera = cam;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    rec.images.push_back({"", "img" + std::to_string(i), std::nullopt});
    rec.features.push_back(static_cast<int>(feats[i].xy.size()));
  }
  ReconstructionOptions o;
  o.progress = ProgressStyle::Silent;
  sfm_components(rec, feats, pairs, o);
  ASSERT_EQ(rec.components.size(), 2u);
  EXPECT_EQ(rec.components[0].images, (std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7}));
  EXPECT_EQ(rec.components[1].images, (std::vector<int>{8, 9, 10, 11, 12}));
  EXPECT_EQ(rec.unregistered, (std::vector<int>{13}));
}

}  // namespace
}  // namespace pitlab::estimators
