// Features, matching and tracks on synthetic data whose truth is known: noise images for the
// detector's budget and coverage, projected 3D points with corrupted correspondences for the
// epipolar RANSAC, and hand-made match graphs for union-find.
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <random>

#include "../core/test_util.hpp"
#include "pitlab/estimators/features.hpp"
#include "pitlab/estimators/reconstruction.hpp"

namespace pitlab::estimators {
namespace {
using test::TempDir;

cv::Mat noise_image(int w, int h, std::uint64_t seed) {
  cv::Mat img(h, w, CV_8UC1);
  cv::RNG rng(seed);
  rng.fill(img, cv::RNG::UNIFORM, 0, 255);
  cv::GaussianBlur(img, img, cv::Size(0, 0), 1.5);
  return img;
}

TEST(Features, BudgetAndGridCoverage) {
  const cv::Mat img = noise_image(640, 480, 1);
  FeatureOptions o;
  o.max_features = 800;
  o.grid = 4;
  const Features f = detect_features(img, o);
  ASSERT_EQ(f.xy.size(), 800u);
  EXPECT_EQ(f.descriptors.rows, 800);
  EXPECT_EQ(f.descriptors.type(), CV_32F);
  std::vector<int> cells(16, 0);
  for (const auto& p : f.xy) ++cells[static_cast<std::size_t>(std::min(3, int(p.y() * 4 / 480)) * 4 + std::min(3, int(p.x() * 4 / 640)))];
  for (int c : cells) EXPECT_GE(c, 800 / 16 - 5) << "every cell gets its share";
  o.type = FeatureType::Orb;
  EXPECT_EQ(detect_features(img, o).descriptors.type(), CV_8U);
}

// Keypoint positions must be unbiased: Gaussian blobs (sigma 3 px) drawn at known sub-pixel
// centres (OpenCV convention: pixel i's centre at i) are found at those centres. A blob's centre
// is defined to well under 0.01 px (noise-free, symmetric), so a mean offset above 0.02 px is a
// coordinate convention error. OpenCV's SIFT alone is off by +0.25 px in x and y (features.cpp
// corrects it); a quarter pixel is the order of the whole error budget of a survey.
TEST(Features, KeypointsAreUnbiasedOnBlobsAtKnownCentres) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::Vector2d> centres;
  for (int gy = 0; gy < 8; ++gy)
    for (int gx = 0; gx < 12; ++gx) centres.push_back(Eigen::Vector2d(25 + gx * 48, 25 + gy * 48) + test::draws(u, u, rng));
  cv::Mat img(400, 600, CV_8UC1);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      double v = 128;
      for (const auto& c : centres)
        if (const double d2 = (Eigen::Vector2d(x, y) - c).squaredNorm(); d2 < 400) v += 100 * std::exp(-d2 / 18.0);
      img.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(std::lround(v));
    }
  for (const FeatureType type : {FeatureType::Sift, FeatureType::Akaze}) {
    FeatureOptions o;
    o.type = type;
    const Features f = detect_features(img, o);
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    int n = 0;
    for (const auto& k : f.xy) {
      const Eigen::Vector2d p = k.cast<double>();
      const auto nearest = *std::min_element(centres.begin(), centres.end(),
                                             [&](const auto& a, const auto& b) { return (a - p).squaredNorm() < (b - p).squaredNorm(); });
      if ((nearest - p).norm() < 1.5) sum += p - nearest, ++n;
    }
    ASSERT_GT(n, 90) << "blobs found";
    EXPECT_LT((sum / n).cwiseAbs().maxCoeff(), 0.02) << "type " << static_cast<int>(type) << ": mean offset " << (sum / n).transpose();
  }
}

TEST(Features, CacheReturnsTheSameFeaturesAndRejectsBadImages) {
  TempDir dir;
  cv::imwrite((dir / "a.png").string(), noise_image(320, 240, 2));
  FeatureOptions o;
  o.max_features = 300;
  const Features f1 = image_features(dir / "a.png", o, dir / "cache");
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir / "cache"), {}), 1);
  const Features f2 = image_features(dir / "a.png", o, dir / "cache");
  ASSERT_EQ(f1.xy.size(), f2.xy.size());
  EXPECT_EQ(f1.xy[17], f2.xy[17]);
  EXPECT_EQ(cv::norm(f1.descriptors, f2.descriptors), 0.0);
  test::write_file(dir / "b.png", "not a png");
  PITLAB_EXPECT_INPUT_ERROR(image_features(dir / "b.png", o, dir / "cache"), "b.png", "not an image");
  cv::imwrite((dir / "flat.png").string(), cv::Mat(240, 320, CV_8UC1, cv::Scalar(128)));
  PITLAB_EXPECT_INPUT_ERROR(image_features(dir / "flat.png", o, dir / "cache"), "flat.png", "no features");
}

// 400 points seen by two cameras 10 m apart at 50 m; 20 % of the correspondences in image b are
// moved to random positions (same descriptors, so the matcher pairs them). RANSAC on the essential
// matrix must keep the true ones (0.5 px noise, 3 px threshold) and reject the moved ones.
TEST(Matching, EpipolarRansacSeparatesTrueFromCorruptedMatches) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> ux(-20, 20), uz(-3, 3), upx(0, 640);
  std::normal_distribution<double> noise(0.0, 0.5), desc(0.0, 1.0);
  Camera cam;
  cam.width_px = 640, cam.height_px = 480, cam.fx_px = cam.fy_px = 800, cam.cx_px = 319.5, cam.cy_px = 239.5;
  Features a, b;
  a.descriptors.create(400, 128, CV_32F);
  b.descriptors.create(400, 128, CV_32F);
  std::vector<bool> corrupted;
  for (int k = 0; k < 400; ++k) {
    const Eigen::Vector3d p = test::draws(ux, ux, uz, rng).cwiseProduct(Eigen::Vector3d(1.0, 0.75, 1.0));
    const Eigen::Vector3d ca(p.x(), -p.y(), 50 - p.z()), cb(p.x() - 10, -p.y(), 50 - p.z());  // nadir cameras
    const Eigen::Vector2d xa = *cam.project(ca), xb = *cam.project(cb);
    a.xy.push_back((xa + test::draws(noise, noise, rng)).cast<float>());
    const bool bad = k % 5 == 0;
    corrupted.push_back(bad);
    b.xy.push_back(bad ? Eigen::Vector2f(test::draws(upx, upx, rng).cwiseProduct(Eigen::Vector2d(1.0, 0.75)).cast<float>())
                       : Eigen::Vector2f((xb + test::draws(noise, noise, rng)).cast<float>()));
    for (int d = 0; d < 128; ++d) {
      const float v = static_cast<float>(std::abs(desc(rng)));
      a.descriptors.at<float>(k, d) = v;
      b.descriptors.at<float>(k, d) = v + 0.01f * static_cast<float>(desc(rng));
    }
  }
  const PairMatches m = match_pair(a, b, MatchOptions{}, cam);
  EXPECT_TRUE(m.essential);
  EXPECT_EQ(m.putative, 400);
  int kept_true = 0, kept_bad = 0;
  for (const auto& [i, j] : m.matches) {
    EXPECT_EQ(i, j);
    (corrupted[static_cast<std::size_t>(i)] ? kept_bad : kept_true)++;
  }
  EXPECT_GE(kept_true, 0.95 * 320);
  EXPECT_LE(kept_bad, 4);  // a moved point can land near its epipolar line by chance
  // Without intrinsics: the fundamental matrix (8-point RANSAC).
  const PairMatches f = match_pair(a, b, MatchOptions{}, std::nullopt);
  EXPECT_FALSE(f.essential);
  EXPECT_GE(static_cast<int>(f.matches.size()), 300);
}

TEST(Tracks, UnionFindChainsAndDropsInconsistentTracks) {
  auto pair = [](int i, int j, std::vector<std::pair<int, int>> m) {
    PairMatches p;
    p.i = i, p.j = j, p.matches = std::move(m);
    return p;
  };
  const PairMatches ab = pair(0, 1, {{0, 0}, {1, 1}}), bc = pair(1, 2, {{0, 5}, {1, 2}}), ba = pair(0, 1, {{2, 1}});
  // Feature 0 of image 0 -> 0 of 1 -> 5 of 2: one track of 3. Features 1 and 2 of image 0 both
  // reach feature 1 of image 1: inconsistent, dropped.
  const auto tracks = build_tracks({ab, bc, ba}, {3, 2, 6});
  ASSERT_EQ(tracks.size(), 1u);
  EXPECT_EQ(tracks[0], (Track{{0, 0}, {1, 0}, {2, 5}}));
  EXPECT_TRUE(build_tracks({ab, bc}, {3, 2, 6}, 4).empty());
}

TEST(Pairs, ExhaustiveNearbyAndSequential) {
  EXPECT_EQ(exhaustive_pairs(5).size(), 10u);
  std::vector<Eigen::Vector3d> line;
  for (int i = 0; i < 10; ++i) line.emplace_back(6.0 * i, 0, 50);
  // Neighbours within 13 m: 2 on each side.
  EXPECT_EQ(nearby_pairs(line, 13.0).size(), 9u + 8u);
  EXPECT_EQ(sequential_pairs(10, 3).size(), 9u + 8u + 7u);
}

}  // namespace
}  // namespace pitlab::estimators

namespace pitlab::estimators {
namespace {

// Footprint pairs: a camera 30 m above the ground with a 45 x 30 m footprint (half diagonal 27 m)
// pairs with one 50 m away (circles overlap: 54 m) but not with one 60 m away; a camera twice as
// high has twice the footprint. Nearest pairs: each with its k nearest.
TEST(Pairs, FootprintAndNearest) {
  Camera c;
  c.width_px = 900, c.height_px = 600, c.fx_px = c.fy_px = 600, c.cx_px = 449.5, c.cy_px = 299.5;
  const std::vector<Eigen::Vector3d> p{{0, 0, 130}, {50, 0, 130}, {110, 0, 130}, {110, 100, 160}};
  // Radii 27 m at 30 m and 54 m at 60 m: 0-1 at 50 m < 54 pair; 1-2 at 60 m > 54, 2-3 at 100 m > 81 no.
  EXPECT_EQ(footprint_pairs(p, c, 100.0), (std::vector<std::pair<int, int>>{{0, 1}}));
  const std::vector<Eigen::Vector3d> q{{0, 0, 0}, {1, 0, 0}, {5, 0, 0}, {20, 0, 0}};
  EXPECT_EQ(nearest_pairs(q, 1), (std::vector<std::pair<int, int>>{{0, 1}, {1, 2}, {2, 3}}));
  EXPECT_EQ(nearest_pairs(q, 1, 10.0), (std::vector<std::pair<int, int>>{{0, 1}, {1, 2}}));
}

}  // namespace
}  // namespace pitlab::estimators
