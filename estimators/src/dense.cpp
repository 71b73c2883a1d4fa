#include "pitlab/estimators/dense.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <mutex>
#include <numbers>

#include "pitlab/core/error.hpp"

namespace pitlab::estimators {
namespace {

cv::Matx33d to_cv(const Eigen::Matrix3d& m) {
  cv::Matx33d r;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) r(a, b) = m(a, b);
  return r;
}

Eigen::Matrix3d to_eigen(const cv::Mat& m) {
  Eigen::Matrix3d r;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) r(a, b) = m.at<double>(a, b);
  return r;
}

// The sparse points in front of a camera that project into its image.
std::vector<int> seen_by(const Camera& cam, const Pose& pose, const std::vector<Eigen::Vector3d>& sparse) {
  std::vector<int> out;
  for (std::size_t k = 0; k < sparse.size(); ++k) {
    const Eigen::Vector3d pc = pose.cam_from_world_point(sparse[k]);
    if (pc.z() <= 0) continue;
    const auto px = cam.project(pc);
    if (px && px->x() >= 0 && px->y() >= 0 && px->x() < cam.width_px && px->y() < cam.height_px) out.push_back(static_cast<int>(k));
  }
  return out;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

}  // namespace

std::string DenseOptions::problem() const {
  if (step_px < 1) return fmt::format("dense: step_px must be >= 1 (got {})", step_px);
  if (block_size < 1 || block_size % 2 == 0) return fmt::format("dense: block_size must be odd and >= 1 (got {})", block_size);
  if (!(min_base_to_depth > 0) || !(max_base_to_depth > min_base_to_depth))
    return fmt::format("dense: need 0 < min_base_to_depth < max_base_to_depth (got {}, {})", min_base_to_depth, max_base_to_depth);
  if (upsample < 1 || upsample > 4) return fmt::format("dense: upsample must be 1 to 4 (got {})", upsample);
  if (!(min_overlap > 0 && min_overlap <= 1)) return fmt::format("dense: min_overlap must be in (0, 1] (got {})", min_overlap);
  return {};
}

DenseResult densify(const Camera& cam, const std::vector<DenseImage>& images, const std::vector<Eigen::Vector3d>& sparse, const DenseOptions& o) {
  if (const std::string p = o.problem(); !p.empty()) throw InputError({}, p);
  if (images.size() < 2) throw InputError({}, fmt::format("dense: {} oriented image(s); dense matching needs at least 2", images.size()));
  for (const auto& im : images)
    if (!std::filesystem::exists(im.path)) throw InputError({im.path.string()}, "dense: image not found");
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t n = images.size();

  // Pair selection: for each reference, among the neighbours of similar orientation at a usable
  // base-to-depth ratio, the one that sees most of the reference's sparse points (ties: the
  // shorter base). Measured on the pool (docs/reconstruction.md): a second partner on the other
  // side, a wider base, matching at twice the resolution, or softer SGM penalties did not reduce
  // the volume error, which comes from the deck's edge fattening into the pool.
  std::vector<std::vector<int>> seen(n);
  for (std::size_t i = 0; i < n; ++i) seen[i] = seen_by(cam, images[i].pose, sparse);
  std::vector<DensePair> pairs;
  std::vector<char> paired(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    std::vector<double> depth;
    for (int k : seen[i]) depth.push_back(images[i].pose.cam_from_world_point(sparse[static_cast<std::size_t>(k)]).z());
    const double z = median(depth);
    DensePair none;
    none.reference = static_cast<int>(i), none.depth_m = z;
    if (seen[i].size() < 20 || !(z > 0)) {
      pairs.push_back(none);
      continue;
    }
    struct Candidate {
      int j;
      double base, overlap, score;
    };
    std::vector<Candidate> cands;
    for (std::size_t j = 0; j < n; ++j) {
      if (j == i) continue;
      // Similar orientation only: an image of the next line, flown the other way, is turned half
      // a circle, and rectifying it would turn both images a quarter each.
      const Eigen::Matrix3d rel = images[j].pose.world_from_cam.transpose() * images[i].pose.world_from_cam;
      if ((rel.trace() - 1.0) / 2.0 < std::cos(30.0 * std::numbers::pi / 180.0)) continue;
      const Eigen::Vector3d dir = images[j].pose.centre - images[i].pose.centre;
      const double b = dir.norm();
      if (b / z < o.min_base_to_depth || b / z > o.max_base_to_depth) continue;
      std::size_t both = 0;
      for (int k : seen[i]) {
        const Eigen::Vector3d pc = images[j].pose.cam_from_world_point(sparse[static_cast<std::size_t>(k)]);
        const auto px = pc.z() > 0 ? cam.project(pc) : std::nullopt;
        both += px && px->x() >= 0 && px->y() >= 0 && px->x() < cam.width_px && px->y() < cam.height_px;
      }
      const double overlap = static_cast<double>(both) / static_cast<double>(seen[i].size());
      if (overlap >= o.min_overlap) cands.push_back({static_cast<int>(j), b, overlap, overlap - 0.01 * b / z});
    }
    const Candidate* first = nullptr;
    for (const auto& c : cands)
      if (!first || c.score > first->score) first = &c;
    if (!first) {
      pairs.push_back(none);
      continue;
    }
    DensePair p = none;
    p.neighbour = first->j, p.base_m = first->base, p.overlap = first->overlap;
    pairs.push_back(p);
    paired[i] = 1;
  }
  if (std::none_of(paired.begin(), paired.end(), [](char x) { return x != 0; }))
    throw InputError({}, "dense: no image has a neighbour with enough overlap and base (is the model's scale in metres? are the images oriented?)");

  const cv::Matx33d K(cam.fx_px, 0, cam.cx_px, 0, cam.fy_px, cam.cy_px, 0, 0, 1);
  const cv::Matx<double, 1, 5> D(cam.distortion.k1, cam.distortion.k2, cam.distortion.p1, cam.distortion.p2, cam.distortion.k3);
  const cv::Size size(cam.width_px, cam.height_px);
  const double f_mean = 0.5 * (cam.fx_px + cam.fy_px);

  struct Part {
    std::vector<Eigen::Vector3d> xyz;
    std::vector<Rgb8> rgb;
    std::vector<double> sigma;
  };
  std::vector<Part> parts(pairs.size());
  Progress progress("pairs matched densely", pairs.size(), o.progress);
  tbb::parallel_for(std::size_t{0}, pairs.size(), [&](std::size_t q) {
    DensePair& p = pairs[q];
    const auto i = static_cast<std::size_t>(p.reference);
    if (p.neighbour < 0) {
      progress.advance();
      return;
    }
    const Pose& a = images[i].pose;
    const Pose& b = images[static_cast<std::size_t>(p.neighbour)].pose;
    // OpenCV's R, T map camera a's coordinates to camera b's: X_b = R X_a + T.
    const Eigen::Matrix3d R = b.world_from_cam.transpose() * a.world_from_cam;
    const Eigen::Vector3d T = b.world_from_cam.transpose() * (a.centre - b.centre);
    cv::Mat R1, R2, P1, P2, Q;
    cv::stereoRectify(K, D, K, D, size, to_cv(R), cv::Vec3d(T.x(), T.y(), T.z()), R1, R2, P1, P2, Q, cv::CALIB_ZERO_DISPARITY, 0);
    p.vertical = std::abs(P2.at<double>(1, 3)) > std::abs(P2.at<double>(0, 3));
    cv::Mat m1x, m1y, m2x, m2y;
    cv::initUndistortRectifyMap(K, D, R1, P1, size, CV_32FC1, m1x, m1y);
    cv::initUndistortRectifyMap(K, D, R2, P2, size, CV_32FC1, m2x, m2y);
    const cv::Mat ca = cv::imread(images[i].path.string(), cv::IMREAD_COLOR);
    const cv::Mat cb = cv::imread(images[static_cast<std::size_t>(p.neighbour)].path.string(), cv::IMREAD_COLOR);
    if (ca.empty() || cb.empty() || ca.size() != size || cb.size() != size) {
      progress.advance();
      return;  // reported as a pair with nothing matched
    }
    cv::Mat ra, rb;
    cv::remap(ca, ra, m1x, m1y, cv::INTER_LINEAR);
    cv::remap(cb, rb, m2x, m2y, cv::INTER_LINEAR);
    cv::Mat ga, gb;
    cv::cvtColor(ra, ga, cv::COLOR_BGR2GRAY);
    cv::cvtColor(rb, gb, cv::COLOR_BGR2GRAY);
    if (p.vertical) {
      cv::transpose(ga, ga);
      cv::transpose(gb, gb);
    }
    // Matched at `up` times the resolution: SGBM's sub-pixel disparities lock towards whole pixels
    // (by up to a quarter pixel), which at a depth error of Z^2 / (f B) per pixel makes bands of
    // centimetres on smooth slopes; upsampling shrinks the locking in metric terms by `up`.
    const int up = o.upsample;
    if (up > 1) {
      cv::resize(ga, ga, cv::Size(), up, up, cv::INTER_CUBIC);
      cv::resize(gb, gb, cv::Size(), up, up, cv::INTER_CUBIC);
    }
    const double f = P1.at<double>(0, 0);
    const double ca0 = p.vertical ? P1.at<double>(1, 2) : P1.at<double>(0, 2);
    const double cb0 = p.vertical ? P2.at<double>(1, 2) : P2.at<double>(0, 2);
    const double tf = p.vertical ? P2.at<double>(1, 3) : P2.at<double>(0, 3);  // T_x f (or T_y f)
    const Eigen::Matrix3d R1e = to_eigen(R1);
    // Disparity range from the sparse points both see: d = u_a - u_b along the epipolar line.
    std::vector<double> ds;
    for (int k : seen[i]) {
      const Eigen::Vector3d xr = R1e * a.cam_from_world_point(sparse[static_cast<std::size_t>(k)]);
      if (xr.z() <= 0) continue;
      ds.push_back((tf / xr.z()) * -1.0 + (ca0 - cb0));
    }
    if (ds.size() < 10) {
      progress.advance();
      return;
    }
    std::sort(ds.begin(), ds.end());
    const double lo = ds[ds.size() / 100], hi = ds[ds.size() - 1 - ds.size() / 100];
    p.min_disparity = static_cast<int>(std::floor(lo)) - 16;
    p.disparities = ((static_cast<int>(std::ceil(hi - lo)) + 32 + 15) / 16) * 16;
    auto sgbm = cv::StereoSGBM::create(up * p.min_disparity, up * p.disparities, o.block_size, o.p1 * o.block_size * o.block_size,
                                       o.p2 * o.block_size * o.block_size, 1, 0, o.uniqueness_pct, up * o.speckle_window, up * o.speckle_range,
                                       o.all_paths ? cv::StereoSGBM::MODE_HH : cv::StereoSGBM::MODE_SGBM);
    cv::Mat disp16;
    sgbm->compute(ga, gb, disp16);
    if (p.vertical) cv::transpose(disp16, disp16);
    const short invalid = static_cast<short>((up * p.min_disparity - 1) * 16);
    Part& part = parts[q];
    const Eigen::Matrix3d back = a.world_from_cam * R1e.transpose();  // rectified a -> world
    for (int v = 0; v < size.height; v += o.step_px)
      for (int u = 0; u < size.width; u += o.step_px) {
        const short d16 = disp16.at<short>(v * up, u * up);
        if (d16 <= invalid) continue;
        ++p.matched;
        const double d = d16 / (16.0 * up) - (ca0 - cb0);
        if (!(std::abs(d) > 1e-6)) continue;
        const double z = -tf / d;
        if (!(z > 0)) continue;
        const Eigen::Vector3d xr((u - P1.at<double>(0, 2)) * z / f, (v - P1.at<double>(1, 2)) * z / f, z);
        const Eigen::Vector3d X = back * xr + a.centre;
        // Keep the point only where this image is the nearest camera (horizontally).
        const double own = (X.head<2>() - a.centre.head<2>()).squaredNorm();
        bool nearest = true;
        if (!o.nearest_only) goto keep;
        for (std::size_t j = 0; j < n && nearest; ++j)
          if (j != i && paired[j] && (X.head<2>() - images[j].pose.centre.head<2>()).squaredNorm() < own) nearest = false;
        if (!nearest) continue;
      keep:
        const cv::Vec3b c = ra.at<cv::Vec3b>(v, u);
        part.xyz.push_back(X);
        part.rgb.push_back(Rgb8{c[2], c[1], c[0]});
        part.sigma.push_back(z * z / (f_mean * p.base_m) * o.matching_sigma_px);
      }
    p.kept = part.xyz.size();
    progress.advance();
  });
  progress.finish();

  DenseResult r;
  r.pairs = pairs;
  std::size_t total = 0;
  for (const auto& part : parts) total += part.xyz.size();
  r.cloud.positions.reserve(total);
  r.cloud.colors.reserve(total);
  // Added first, referenced after: adding a field may move the others.
  r.cloud.add_field("sigma_depth_m", ValueType::Float32);
  r.cloud.add_field("views", ValueType::UInt8);
  r.cloud.add_field("image", ValueType::UInt16);
  auto& sigma = *r.cloud.field("sigma_depth_m");
  auto& views = *r.cloud.field("views");
  auto& image = *r.cloud.field("image");
  for (std::size_t q = 0; q < pairs.size(); ++q)
    for (std::size_t k = 0; k < parts[q].xyz.size(); ++k) {
      r.cloud.positions.push_back(parts[q].xyz[k]);
      r.cloud.colors.push_back(parts[q].rgb[k]);
      sigma.values.push_back(parts[q].sigma[k]);
      views.values.push_back(2);
      image.values.push_back(pairs[q].reference);
    }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace pitlab::estimators
