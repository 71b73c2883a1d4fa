// Dense matching on images whose truth is exact: a mesh ray-cast per pixel (core RayCaster, 2 x 2
// samples a pixel) with a texture that is a fixed function of the 3D point (a sum of sinusoids of
// 3 to 18 pixels' wavelength), so every image shows the same surface texture from its own view
// without POV-Ray. Two surfaces: a plane sloping at 17 degrees (every depth, so every fractional
// disparity, occurs: the sub-pixel bias test) and a bench of a pit (flat, a 65-degree face 3 m
// high, flat: the steep face that block matching loses).
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <fmt/format.h>
#include <functional>
#include <random>
#include <tuple>

#include "../core/test_util.hpp"
#include "pitlab/core/polygon.hpp"
#include "pitlab/core/ray_caster.hpp"
#include "pitlab/estimators/dense.hpp"
#include "pitlab/validation/dense_score.hpp"

namespace pitlab::estimators {
namespace {
using test::TempDir;

struct Wave {
  Eigen::Vector3d k;
  double phase, amplitude;
};

std::vector<Wave> texture_waves() {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Wave> w;
  for (int i = 0; i < 24; ++i) {
    const double lambda = 0.1 + 0.5 * u(rng);  // metres: 3 to 18 pixels at 3.3 cm GSD
    const Eigen::Vector3d d = test::draws(u, u, u, rng) - Eigen::Vector3d::Constant(0.5);
    w.push_back({d.normalized() * (2 * 3.14159265358979 / lambda), 2 * 3.14159265358979 * u(rng), 0.5 + u(rng)});
  }
  return w;
}

double texture(const std::vector<Wave>& waves, const Eigen::Vector3d& x) {
  double s = 0, a = 0;
  for (const auto& w : waves) s += w.amplitude * std::sin(w.k.dot(x) + w.phase), a += w.amplitude;
  return 128 + 300 * s / a;
}

Camera test_camera() {
  Camera c;
  c.width_px = 320, c.height_px = 240, c.fx_px = c.fy_px = 300, c.cx_px = 159.5, c.cy_px = 119.5;
  return c;
}

// Nadir views 10 m above the ground on a 3 x 2 grid, 1.5 m apart (B / Z 0.15), the surface's grey
// level at a point given by `shade` (default: texture() of texture_waves()).
std::vector<DenseImage> render(const TempDir& dir, const Mesh& mesh, const Camera& cam, std::vector<Eigen::Vector3d>* sparse,
                               const std::function<double(const Eigen::Vector3d&)>& shade) {
  const RayCaster rc(mesh);
  std::vector<DenseImage> images;
  for (int gy = 0; gy < 2; ++gy)
    for (int gx = 0; gx < 3; ++gx) {
      const Eigen::Vector3d c(-1.5 + 1.5 * gx, -0.75 + 1.5 * gy, 10);
      DenseImage im{dir / fmt::format("v{}{}.png", gx, gy), fmt::format("v{}{}", gx, gy), Pose::look_at(c, {c.x(), c.y(), 0}, {0, 1, 0})};
      cv::Mat img(cam.height_px, cam.width_px, CV_8UC3);
      for (int v = 0; v < cam.height_px; ++v)
        for (int u = 0; u < cam.width_px; ++u) {
          double sum = 0;
          for (double dv : {-0.25, 0.25})
            for (double du : {-0.25, 0.25}) {
              const Eigen::Vector3d ray = im.pose.world_from_cam * Eigen::Vector3d((u + du - cam.cx_px) / cam.fx_px, (v + dv - cam.cy_px) / cam.fy_px, 1);
              const auto hit = rc.first_hit(c, ray);
              sum += hit ? shade(hit->point) : 0.0;
            }
          const auto g = static_cast<unsigned char>(std::clamp(std::lround(sum / 4), 0L, 255L));
          img.at<cv::Vec3b>(v, u) = {g, g, g};
        }
      cv::imwrite(im.path.string(), img);
      images.push_back(im);
    }
  // Sparse points: the surface on a 0.5 m grid (what an SfM would have triangulated).
  for (double x = -3; x <= 3; x += 0.5)
    for (double y = -3; y <= 3; y += 0.5)
      if (const auto hit = rc.first_hit({x, y, 50}, {0, 0, -1})) sparse->push_back(hit->point);
  return images;
}

std::vector<DenseImage> render(const TempDir& dir, const Mesh& mesh, const Camera& cam, std::vector<Eigen::Vector3d>* sparse,
                               const std::vector<Wave>& waves = texture_waves()) {
  return render(dir, mesh, cam, sparse, [&waves](const Eigen::Vector3d& x) { return texture(waves, x); });
}

Mesh quad(std::vector<Eigen::Vector3d> pts) {
  Mesh m;
  std::vector<Mesh::Vertex_index> v;
  for (const auto& p : pts) v.push_back(m.add_vertex(MeshPoint(p.x(), p.y(), p.z())));
  for (std::size_t k = 0; k + 3 < v.size() + 0; k += 2) {  // a strip: (0 1 3 2), (2 3 5 4), ...
    m.add_face(v[k], v[k + 1], v[k + 3]);
    m.add_face(v[k], v[k + 3], v[k + 2]);
  }
  return m;
}

// Disparity error of each point against the pair geometry of its image's first source, binned
// by the fractional part of its true disparity f B / Z: pixel locking of a sub-pixel fit shows as
// a pattern over the bins (up to a quarter pixel for SGBM's parabola); a continuous matcher is flat.
std::vector<double> bias_by_fraction(const DenseResult& r, const std::vector<DenseImage>& images, const Camera& cam, const RayCaster& rc) {
  std::vector<double> sum(10, 0.0), n(10, 0.0);
  const auto* img = r.cloud.field("image");
  for (std::size_t k = 0; k < r.cloud.size(); ++k) {
    const int i = static_cast<int>(img->values[k]);
    const auto& p = *std::find_if(r.pairs.begin(), r.pairs.end(), [&](const DensePair& q) { return q.reference == i; });
    const Pose& a = images[static_cast<std::size_t>(i)].pose;
    const double base = (images[static_cast<std::size_t>(p.neighbour)].pose.centre - a.centre).norm();
    const Eigen::Vector3d x = r.cloud.positions[k];
    const auto hit = rc.first_hit(a.centre, x - a.centre);
    if (!hit) continue;
    const double z_est = a.cam_from_world_point(x).z(), z_true = a.cam_from_world_point(hit->point).z();
    const double d_true = cam.fx_px * base / z_true, err = cam.fx_px * base / z_est - d_true;
    const int bin = std::min(9, static_cast<int>((d_true - std::floor(d_true)) * 10));
    sum[static_cast<std::size_t>(bin)] += err, n[static_cast<std::size_t>(bin)] += 1;
  }
  for (int b = 0; b < 10; ++b) sum[static_cast<std::size_t>(b)] /= std::max(1.0, n[static_cast<std::size_t>(b)]);
  return sum;
}

double spread(const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()) - *std::min_element(v.begin(), v.end()); }

// Issue 25: the disparity error against the fractional part of the disparity must be flat
// within 0.05 px. PatchMatch's continuous depths are; SGBM's parabola fit is printed beside it.
TEST(DenseSynthetic, SlantedPlaneHasNoSubPixelBias) {
  TempDir dir;
  const Camera cam = test_camera();
  // z = 0.3 y over [-6, 6]^2: 16.7 degrees, depth 8.2 to 11.8 m across the images.
  const Mesh mesh = quad({{-6, -6, -1.8}, {6, -6, -1.8}, {-6, 6, 1.8}, {6, 6, 1.8}});
  const RayCaster rc(mesh);
  std::vector<Eigen::Vector3d> sparse;
  const auto images = render(dir, mesh, cam, &sparse);
  DenseOptions o;
  o.matcher = DenseMatcher::PatchMatch;
  o.progress = ProgressStyle::Silent;
  const DenseResult pm = densify(cam, images, sparse, o);
  const std::vector<double> pm_bias = bias_by_fraction(pm, images, cam, rc);
  // The depth-map cache: a run that fills it and one that reads it give the uncached cloud exactly.
  o.cache_dir = dir / "maps";
  for (int pass = 0; pass < 2; ++pass) {
    const DenseResult again = densify(cam, images, sparse, o);
    ASSERT_EQ(again.cloud.size(), pm.cloud.size()) << "pass " << pass;
    EXPECT_EQ(again.cloud.positions, pm.cloud.positions) << "pass " << pass;
  }
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir / "maps"), std::filesystem::directory_iterator()), 12);  // depth + normals per image
  o.cache_dir.clear();
  o.matcher = DenseMatcher::Sgm;
  const DenseResult sgm = densify(cam, images, sparse, o);
  const std::vector<double> sgm_bias = bias_by_fraction(sgm, images, cam, rc);
  std::printf("mean disparity error (px) by fractional disparity 0.0 .. 0.9:\n  patchmatch");
  for (double b : pm_bias) std::printf(" %+.3f", b);
  std::printf("  (spread %.3f, %zu points)\n  sgm       ", spread(pm_bias), pm.cloud.size());
  for (double b : sgm_bias) std::printf(" %+.3f", b);
  std::printf("  (spread %.3f, %zu points)\n", spread(sgm_bias), sgm.cloud.size());
  EXPECT_LT(spread(pm_bias), 0.05);
  EXPECT_GT(pm.cloud.size(), 15000u);  // 19,457 measured; SGBM 15,705
}

// A pit's bench in small: flat ground, a 65-degree face 3 m high, flat ground 3 m higher. The
// face is scored as the benchmarks score a cloud (validation/dense_score.hpp), by slope class.
Mesh bench_mesh() {
  const double run = 3.0 / std::tan(65.0 * 3.14159265358979 / 180.0);  // 1.40 m
  return quad({{-6, -6, 0}, {6, -6, 0}, {-6, -run / 2, 0}, {6, -run / 2, 0}, {-6, run / 2, 3}, {6, run / 2, 3}, {-6, 6, 3}, {6, 6, 3}});
}

// Scores within tau = the listed multiples of the lower ground's GSD (3.3 cm), inside 5 x 4 m around the face.
validation::DenseScoreOptions bench_scoring(const Camera& cam, std::vector<double> gsds) {
  validation::DenseScoreOptions so;
  for (double g : gsds) so.tau_m.push_back(g * 10.0 / cam.fx_px);
  so.sample_spacing_m = 0.02;
  Polygon area;
  area.outer = {{-2.5, -2}, {2.5, -2}, {2.5, 2}, {-2.5, 2}};
  so.area = area;
  return so;
}

// A scene rendered by render(): its mesh, the caster the scores use, the images, their true
// poses and the sparse points.
struct RenderedScene {
  explicit RenderedScene(Mesh m) : mesh(std::move(m)), rc(mesh), images(render(dir, mesh, cam, &sparse)) {
    for (const auto& im : images) poses.push_back(im.pose);
  }
  TempDir dir;
  const Camera cam = test_camera();
  const Mesh mesh;
  const RayCaster rc;
  std::vector<Eigen::Vector3d> sparse;
  const std::vector<DenseImage> images;
  std::vector<Pose> poses;
};

TEST(DenseSynthetic, SteepBenchFaceIsReconstructed) {
  const RenderedScene scene(bench_mesh());
  const auto& [cam, mesh, rc, sparse, images, poses] = std::tie(scene.cam, scene.mesh, scene.rc, scene.sparse, scene.images, scene.poses);
  const validation::DenseScoreOptions so = bench_scoring(cam, {1, 2});
  DenseOptions o;
  o.progress = ProgressStyle::Silent;
  std::printf("steep face (65 deg): completeness / accuracy at 1 and 2 GSD; flat ground beside it\n");
  validation::DenseScore score[2];
  for (int k = 0; k < 2; ++k) {
    o.matcher = k == 0 ? DenseMatcher::PatchMatch : DenseMatcher::Sgm;
    const DenseResult r = densify(cam, images, sparse, o);
    score[k] = validation::score_dense(r.cloud.positions, mesh, rc, cam, poses, so);
    const auto& steep = score[k].classes[2];
    const auto& flat = score[k].classes[0];
    std::printf("  %-10s steep %.3f / %.3f, %.3f / %.3f (%zu samples); flat %.3f / %.3f, %.3f / %.3f\n", k == 0 ? "patchmatch" : "sgm",
                steep.at[0].completeness, steep.at[0].accuracy, steep.at[1].completeness, steep.at[1].accuracy, steep.samples,
                flat.at[0].completeness, flat.at[0].accuracy, flat.at[1].completeness, flat.at[1].accuracy);
  }
  // Measured (PatchMatch / SGBM): the face's points within 1 GSD of the true face 0.979 / 0.752,
  // the face's samples within 2 GSD of a point 0.923 / 0.832 (one point every 2 pixels, which the
  // face's foreshortening spreads 2.4 times wider along its slope), the flat ground's within
  // 1 GSD 0.855 / 0.581 (at most about 0.76 within 1 GSD of a perfect 2-pixel grid, more with
  // the neighbouring images' points).
  const auto& steep = score[0].classes[2];
  ASSERT_GT(steep.samples, 1000u);
  EXPECT_GT(steep.at[0].accuracy, 0.9);
  EXPECT_GT(steep.at[1].completeness, 0.85);
  EXPECT_GT(score[0].classes[0].at[0].completeness, 0.8);
}


// PatchMatch's planes between their pixels (issue 25: a point per pixel at a quarter of the
// matching): at step 1 on planes every second pixel (pm_stride 2) the points between the planes'
// pixels lie on the plane of the pixel above-left of them. Against matching every pixel
// (pm_stride 1) on the bench: as accurate within 1 GSD (the planes are the surface the windows
// matched, not a smoothing), as complete at 1 GSD on the flat ground and the face, with about four
// times the points of step 2.
TEST(DenseSynthetic, PlanesBetweenTheirPixelsAreAsGoodAsMatchingEveryPixel) {
  const RenderedScene scene(bench_mesh());
  const auto& [cam, mesh, rc, sparse, images, poses] = std::tie(scene.cam, scene.mesh, scene.rc, scene.sparse, scene.images, scene.poses);
  const validation::DenseScoreOptions so = bench_scoring(cam, {1});
  DenseOptions o;
  o.progress = ProgressStyle::Silent;
  o.matcher = DenseMatcher::PatchMatch;
  std::size_t points[3];
  validation::DenseScore score[3];
  const char* label[3] = {"step 2, planes every 2 px", "step 1, planes every 2 px", "step 1, planes every pixel"};
  for (int k = 0; k < 3; ++k) {
    o.step_px = k == 0 ? 2 : 1;
    o.pm_stride = k == 2 ? 1 : 2;
    const DenseResult r = densify(cam, images, sparse, o);
    points[k] = r.cloud.size();
    score[k] = validation::score_dense(r.cloud.positions, mesh, rc, cam, poses, so);
    std::printf("  %-27s %6zu points; within 1 GSD: accuracy %.3f, completeness flat %.3f, steep %.3f\n", label[k], points[k],
                score[k].at[0].accuracy, score[k].classes[0].at[0].completeness, score[k].classes[2].at[0].completeness);
  }
  EXPECT_GT(points[1], 3 * points[0]);
  EXPECT_GT(score[1].at[0].accuracy, score[2].at[0].accuracy - 0.03);
  EXPECT_GT(score[1].classes[0].at[0].completeness, score[2].classes[0].at[0].completeness - 0.03);
  EXPECT_GT(score[1].classes[2].at[0].completeness, score[2].classes[2].at[0].completeness - 0.05);
  EXPECT_GT(score[1].classes[0].at[0].completeness, score[0].classes[0].at[0].completeness + 0.05);
}


// Smoothing before PatchMatch (pm_smoothing_px) on flat ground with a weak texture, the flight's
// sensor noise (1.5 grey levels) and JPEG at quality 95 (flights/pool_rtk.yaml's effects), for two
// textures (each rendered with 2 x 2 point samples a pixel, as POV-Ray's adaptive anti-aliasing
// leaves a low-contrast surface): (a) detail finer than the pixel (0.3-0.6 px wavelengths, like
// the granite of pitlab's concrete deck at 4 cm GSD) over a coarse pattern: its samples differ from
// view to view (aliasing), noise to the matcher, and smoothing by 0.8 px must cut the heights'
// NMAD by at least a fifth; (b) a grain of 1.1-1.6 px that every view samples alike (a camera's
// optics band-limit real images so): signal, which smoothing removes, so the NMAD must be lower
// without it. Hence smoothing is off by default and on in the studies of rendered scenes.
// Measured NMAD (GSD), off / 0.8 px: (a) 0.42 / 0.31, (b) 0.53 / 0.91.
TEST(DenseSynthetic, SmoothingHelpsAliasedTextureAndHurtsABandLimitedGrain) {
  TempDir dir;
  const Camera cam = test_camera();
  const Mesh mesh = quad({{-6, -6, 0}, {6, -6, 0}, {-6, 6, 0}, {6, 6, 0}});
  const double gsd = 10.0 / cam.fx_px, two_pi = 2 * 3.14159265358979;
  double nmad[2][2];
  for (int t = 0; t < 2; ++t) {
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(0, 1);
    std::vector<Wave> waves;
    for (int i = 0; i < 24; ++i) {
      const bool fine = i < 16;
      const double lambda = fine ? gsd * (t == 0 ? 0.3 + 0.3 * u(rng) : 1.1 + 0.5 * u(rng)) : (t == 0 ? gsd * (3 + 7 * u(rng)) : 0.3 + 0.5 * u(rng));
      const double a = two_pi * u(rng);
      waves.push_back({Eigen::Vector3d(std::cos(a), std::sin(a), 0) * (two_pi / lambda), two_pi * u(rng), fine ? 1.0 : (t == 0 ? 0.6 : 0.25)});
    }
    std::vector<Eigen::Vector3d> sparse;
    const TempDir sub;
    auto images = render(sub, mesh, cam, &sparse, waves);
    std::mt19937_64 noise_rng(5);
    std::normal_distribution<double> noise(0.0, 1.5);
    for (auto& im : images) {
      cv::Mat img = cv::imread(im.path.string(), cv::IMREAD_COLOR);
      for (int v = 0; v < img.rows; ++v)
        for (int x = 0; x < img.cols; ++x) {
          const double g = 128 + (img.at<cv::Vec3b>(v, x)[0] - 128.0) / 6.0 + noise(noise_rng);
          const auto b = static_cast<unsigned char>(std::clamp(std::lround(g), 0L, 255L));
          img.at<cv::Vec3b>(v, x) = {b, b, b};
        }
      im.path.replace_extension(".jpg");
      cv::imwrite(im.path.string(), img, {cv::IMWRITE_JPEG_QUALITY, 95});
    }
    DenseOptions o;
    o.matcher = DenseMatcher::PatchMatch;
    o.progress = ProgressStyle::Silent;
    for (int k = 0; k < 2; ++k) {
      o.pm_smoothing_px = k == 0 ? 0.0 : 0.8;
      const DenseResult r = densify(cam, images, sparse, o);
      std::vector<double> dev;
      for (const auto& p : r.cloud.positions)
        if (std::abs(p.x()) < 2.5 && std::abs(p.y()) < 2) dev.push_back(std::abs(p.z()));  // the truth is z = 0
      ASSERT_GT(dev.size(), 2000u);
      std::nth_element(dev.begin(), dev.begin() + static_cast<std::ptrdiff_t>(dev.size() / 2), dev.end());
      nmad[t][k] = 1.4826 * dev[dev.size() / 2];
      std::printf("  %s, smoothing %.1f px: %zu points, NMAD about the true plane %.4f m (%.2f GSD)\n", t == 0 ? "aliased detail" : "band-limited grain",
                  o.pm_smoothing_px, dev.size(), nmad[t][k], nmad[t][k] / gsd);
    }
  }
  EXPECT_LT(nmad[0][1], 0.8 * nmad[0][0]);
  EXPECT_LT(nmad[1][0], nmad[1][1]);
}

// Foreground fattening at a vertical wall (issue 25, the pool's coping): a basin's floor (z = 0,
// y < 0) and a deck 1.5 m higher (y > 0) meet at a vertical wall along y = 0, the deck bright
// stone and the floor darker tile (grey means 175 and 95, the same texture at half contrast on
// both; the pool's coping and tiles differ so). A plain NCC window across the edge is dominated by
// whichever side it holds more of, so pixels of the floor beside the wall take the deck's plane
// and the deck spreads over the basin by up to a window radius; weighting the window by grey-level
// similarity to its centre (pm_bilateral_sigma, Schoenberger et al. 2016) keeps each pixel on its
// own side. Counted: points 5 to 40 cm either side of the wall off their true level (floor or deck)
// by more than 10 cm, per metre of wall. Measured (plain / sigma 12): 29 / 8 of 870 / 813 points in
// the bands; the test asks for less than half, with at most a tenth fewer points.
TEST(DenseSynthetic, BilateralNccKeepsTheDeckFromSpreadingOverTheBasin) {
  const Mesh mesh = quad({{-6, -6, 0}, {6, -6, 0}, {-6, 0, 0}, {6, 0, 0}, {-6, 0, 1.5}, {6, 0, 1.5}, {-6, 6, 1.5}, {6, 6, 1.5}});
  const std::vector<Wave> waves = texture_waves();
  TempDir dir;
  const Camera cam = test_camera();
  std::vector<Eigen::Vector3d> sparse;
  const auto images = render(dir, mesh, cam, &sparse, [&waves](const Eigen::Vector3d& x) {
    return (x.y() > 1e-6 && x.z() > 1.5 - 1e-6 ? 175.0 : 95.0) + 0.5 * (texture(waves, x) - 128);
  });
  DenseOptions o;
  o.matcher = DenseMatcher::PatchMatch;
  o.progress = ProgressStyle::Silent;
  double wrong_per_m[2], band_points[2];
  for (int k = 0; k < 2; ++k) {
    o.pm_bilateral_sigma = k == 0 ? 0.0 : 12.0;
    const DenseResult r = densify(cam, images, sparse, o);
    double wrong = 0, n = 0;
    for (const auto& p : r.cloud.positions) {
      if (std::abs(p.x()) > 2.0 || std::abs(p.y()) < 0.05 || std::abs(p.y()) > 0.4) continue;
      n += 1;
      wrong += std::abs(p.z() - (p.y() < 0 ? 0.0 : 1.5)) > 0.1 ? 1 : 0;
    }
    wrong_per_m[k] = wrong / 4.0, band_points[k] = n;
    std::printf("  bilateral sigma %4.1f: %5.0f points within 5-40 cm of the wall, %5.0f off their level per metre of wall\n",
                o.pm_bilateral_sigma, n, wrong_per_m[k]);
  }
  EXPECT_GT(band_points[1], 0.9 * band_points[0]);
  EXPECT_LT(wrong_per_m[1], 0.5 * wrong_per_m[0]);
}

}  // namespace
}  // namespace pitlab::estimators
