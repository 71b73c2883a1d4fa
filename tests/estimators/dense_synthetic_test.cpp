// Dense matching on images whose truth is exact: a mesh ray-cast per pixel (core RayCaster, 2 x 2
// samples a pixel) with a texture that is a fixed function of the 3D point (a sum of sinusoids of
// 3 to 18 pixels' wavelength), so every image shows the same surface texture from its own view
// without POV-Ray. Two surfaces: a plane sloping at 17 degrees (every depth, so every fractional
// disparity, occurs: the sub-pixel bias test) and a bench of a pit (flat, a 65-degree face 3 m
// high, flat: the steep face that block matching loses).
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <fmt/format.h>
#include <random>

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
    Eigen::Vector3d d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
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

// Nadir views 10 m above the ground on a 3 x 2 grid, 1.5 m apart (B / Z 0.15).
std::vector<DenseImage> render(const TempDir& dir, const Mesh& mesh, const Camera& cam, std::vector<Eigen::Vector3d>* sparse) {
  const RayCaster rc(mesh);
  const auto waves = texture_waves();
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
              sum += hit ? texture(waves, hit->point) : 0.0;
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
TEST(DenseSynthetic, SteepBenchFaceIsReconstructed) {
  TempDir dir;
  const Camera cam = test_camera();
  const double run = 3.0 / std::tan(65.0 * 3.14159265358979 / 180.0);  // 1.40 m
  const Mesh mesh = quad({{-6, -6, 0}, {6, -6, 0}, {-6, -run / 2, 0}, {6, -run / 2, 0}, {-6, run / 2, 3}, {6, run / 2, 3}, {-6, 6, 3}, {6, 6, 3}});
  const RayCaster rc(mesh);
  std::vector<Eigen::Vector3d> sparse;
  const auto images = render(dir, mesh, cam, &sparse);
  std::vector<Pose> poses;
  for (const auto& im : images) poses.push_back(im.pose);
  validation::DenseScoreOptions so;
  const double gsd = 10.0 / cam.fx_px;  // 3.3 cm on the lower ground
  so.tau_m = {gsd, 2 * gsd};
  so.sample_spacing_m = 0.02;
  Polygon area;
  area.outer = {{-2.5, -2}, {2.5, -2}, {2.5, 2}, {-2.5, 2}};
  so.area = area;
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

}  // namespace
}  // namespace pitlab::estimators
