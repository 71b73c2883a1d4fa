#include "pitlab/estimators/dense.hpp"

#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <limits>
#include <cmath>
#include <fmt/format.h>
#include <mutex>
#include <numbers>
#include <optional>

#include "pitlab/core/error.hpp"
#include "pitlab/core/median.hpp"
#include "pitlab/core/rng.hpp"
#include "pitlab/core/text.hpp"
#include "patchmatch.hpp"

namespace pitlab::estimators {
namespace fs = std::filesystem;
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

// A reference image's depth map in its rectified frame: a pinhole without distortion whose axes
// are the camera's turned by the rectification rotation.
struct DepthMap {
  Eigen::Matrix3d rect_from_world = Eigen::Matrix3d::Identity();
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double f = 0, cx = 0, cy = 0, base_m = 0;
  double px_scale = 1.0;  // image pixels per map pixel (PatchMatch's stride)
  int step = 1;           // image pixels between fusion candidates
  cv::Mat depth;   // CV_32F, z in metres (model units), NaN where unmatched
  cv::Mat colour;  // rectified BGR image, full resolution
  cv::Mat normals; // CV_32FC3 unit normals in the rectified frame (PatchMatch's planes); empty: from the depths

  // Where a world point falls in this map: its nearest pixel (possibly outside the image) and its
  // depth along the rectified axis; nullopt behind the camera.
  struct Seen {
    int u = 0, v = 0;
    double z = 0.0;
    Eigen::Vector3d ray = Eigen::Vector3d::Zero();  // the point's direction in the rectified frame, z = 1
  };
  std::optional<Seen> seen(const Eigen::Vector3d& x) const {
    const Eigen::Vector3d r = rect_from_world * (x - centre);
    if (!(r.z() > 0)) return std::nullopt;
    return Seen{static_cast<int>(std::lround(f * r.x() / r.z() + cx)), static_cast<int>(std::lround(f * r.y() / r.z() + cy)), r.z(), r / r.z()};
  }
  // PatchMatch's plane normal at an in-image pixel, in the rectified frame (towards the camera).
  Eigen::Vector3d plane_normal(int u, int v) const {
    const cv::Vec3f n = normals.at<cv::Vec3f>(v, u);
    return {n[0], n[1], n[2]};
  }
  // Whether this map's surface at s faces its camera within 45 degrees: with planes, a depth seen
  // at grazing incidence (a steep face from across the pit) is too uncertain to say that a point
  // of another view lies in empty space. Without planes (SGM) always.
  bool squarely(const Seen& s) const {
    if (normals.empty() || !std::isfinite(z_at(s.u, s.v))) return true;
    return std::abs(plane_normal(s.u, s.v).dot(s.ray.normalized())) > std::cos(45.0 * std::numbers::pi / 180.0);
  }
  // The depth this map measured along s's ray: with planes (PatchMatch), the nearest pixel's plane
  // where that ray crosses it, so that a slanted surface is not read a pixel off (on a steep face
  // seen obliquely a pixel is metres of depth); otherwise the nearest pixel's depth.
  double z_along(const Seen& s) const {
    const double z = z_at(s.u, s.v);
    if (normals.empty() || !std::isfinite(z)) return z;
    const double zp = plane_depth(s.u, s.v, s.ray);
    return std::isfinite(zp) ? zp : z;
  }
  // The depth along `ray` (rectified frame, z = 1) where it meets the plane of map pixel (u, v);
  // NaN where that pixel has none, the ray grazes the plane, or meets it behind the camera.
  double plane_depth(int u, int v, const Eigen::Vector3d& ray) const {
    const double z = z_at(u, v);
    if (!std::isfinite(z)) return z;
    const Eigen::Vector3d n = plane_normal(u, v);
    const Eigen::Vector3d x0((u - cx) * z / f, (v - cy) * z / f, z);
    const double denom = n.dot(ray);
    const double zp = std::abs(denom) > 1e-3 ? n.dot(x0) / denom : std::numeric_limits<double>::quiet_NaN();
    return zp > 0 ? zp : std::numeric_limits<double>::quiet_NaN();
  }
  // The fusion candidate at image pixel (x, y): the point of the map pixel that holds it and its
  // depth; between a PatchMatch map's pixels (stride > 1) on that pixel's plane. NaN where unmatched.
  Eigen::Vector3d candidate(int x, int y, double* z) const {
    const int stride = static_cast<int>(px_scale), u = x / stride, v = y / stride;
    *z = z_at(u, v);
    if (x == u * stride && y == v * stride) return point(u, v);
    const Eigen::Vector3d ray((static_cast<double>(x) / stride - cx) / f, (static_cast<double>(y) / stride - cy) / f, 1.0);
    *z = plane_depth(u, v, ray);
    if (!std::isfinite(*z)) return Eigen::Vector3d::Constant(*z);
    return rect_from_world.transpose() * (*z * ray) + centre;
  }
  double z_at(int u, int v) const {
    if (u < 0 || v < 0 || u >= depth.cols || v >= depth.rows) return std::numeric_limits<double>::quiet_NaN();
    return depth.at<float>(v, u);
  }
  // The world point of pixel (u, v), NaN where unmatched.
  Eigen::Vector3d point(int u, int v) const {
    const double z = z_at(u, v);
    if (!std::isfinite(z)) return Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
    return rect_from_world.transpose() * Eigen::Vector3d((u - cx) * z / f, (v - cy) * z / f, z) + centre;
  }
  // Depth precision of the pair at depth z (stereo normal case): Z^2 / (f B) x sigma_px.
  double sigma_m(double z, double sigma_px) const { return z * z / (f * px_scale * base_m) * sigma_px; }
  // Unit surface normal at (u, v) from the points h pixels either side (central differences),
  // towards the camera; NaN where a neighbour is unmatched.
  Eigen::Vector3d normal(int u, int v, int h) const {
    if (!normals.empty()) {
      if (u < 0 || v < 0 || u >= normals.cols || v >= normals.rows || !std::isfinite(z_at(u, v)))
        return Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
      return rect_from_world.transpose() * plane_normal(u, v);  // towards the camera, as PatchMatch keeps it
    }
    const Eigen::Vector3d l = point(u - h, v), r = point(u + h, v), t = point(u, v - h), b = point(u, v + h);
    Eigen::Vector3d nrm = (r - l).cross(b - t);
    if (!nrm.allFinite() || !(nrm.norm() > 0)) return Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
    nrm.normalize();
    return nrm.dot(centre - point(u, v)) < 0 ? -nrm : nrm;
  }
};

}  // namespace

std::string DenseOptions::problem() const {
  if (step_px < 1) return fmt::format("dense: step_px must be >= 1 (got {})", step_px);
  if (pm_stride < 1 || pm_stride > 2) return fmt::format("dense: pm_stride must be 1 or 2 (got {})", pm_stride);
  if (!(pm_smoothing_px >= 0 && pm_smoothing_px <= 5)) return fmt::format("dense: pm_smoothing_px must be 0 to 5 (got {})", pm_smoothing_px);
  if (!(pm_bilateral_sigma >= 0 && pm_bilateral_sigma <= 255))
    return fmt::format("dense: pm_bilateral_sigma must be 0 to 255 grey levels (got {})", pm_bilateral_sigma);
  if (block_size < 1 || block_size % 2 == 0) return fmt::format("dense: block_size must be odd and >= 1 (got {})", block_size);
  if (!(min_base_to_depth > 0) || !(max_base_to_depth > min_base_to_depth))
    return fmt::format("dense: need 0 < min_base_to_depth < max_base_to_depth (got {}, {})", min_base_to_depth, max_base_to_depth);
  if (upsample < 1 || upsample > 4) return fmt::format("dense: upsample must be 1 to 4 (got {})", upsample);
  if (partners < 1 || partners > 4) return fmt::format("dense: partners must be 1 to 4 (got {})", partners);
  if (pm_sources < 1 || pm_sources > 8) return fmt::format("dense: pm_sources must be 1 to 8 (got {})", pm_sources);
  if (pm_iterations < 1 || pm_iterations > 20) return fmt::format("dense: pm_iterations must be 1 to 20 (got {})", pm_iterations);
  if (!(pm_max_cost > 0 && pm_max_cost <= 2)) return fmt::format("dense: pm_max_cost must be in (0, 2] (got {})", pm_max_cost);
  if (!(min_overlap > 0 && min_overlap <= 1)) return fmt::format("dense: min_overlap must be in (0, 1] (got {})", min_overlap);
  if (min_consistent_views < 0) return fmt::format("dense: min_consistent_views must be >= 0 (got {})", min_consistent_views);
  if (!(consistency_sigmas > 0)) return fmt::format("dense: consistency_sigmas must be > 0 (got {})", consistency_sigmas);
  if (!(max_normal_angle_deg > 0 && max_normal_angle_deg <= 180))
    return fmt::format("dense: max_normal_angle_deg must be in (0, 180] (got {})", max_normal_angle_deg);
  if (!(min_texture_sd >= 0)) return fmt::format("dense: min_texture_sd must be >= 0 (got {})", min_texture_sd);
  if (normal_window_px < 1) return fmt::format("dense: normal_window_px must be >= 1 (got {})", normal_window_px);
  return {};
}

DenseResult densify(const Camera& cam, const std::vector<DenseImage>& images, const std::vector<Eigen::Vector3d>& sparse, const DenseOptions& o) {
  if (const std::string p = o.problem(); !p.empty()) throw InputError({}, p);
  if (images.size() < 2) throw InputError({}, fmt::format("dense: {} oriented image(s); dense matching needs at least 2", images.size()));
  for (const auto& im : images)
    if (!std::filesystem::exists(im.path)) throw InputError({im.path.string()}, "dense: image not found");
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t n = images.size();
  const bool pm = o.matcher == DenseMatcher::PatchMatch;

  // Pair selection: for each reference, among the neighbours of similar orientation at a usable
  // base-to-depth ratio, the one that sees most of the reference's sparse points (ties: the
  // shorter base). Measured on the pool (docs/reconstruction.md): a second partner on the other
  // side, a wider base, matching at twice the resolution, or softer SGM penalties did not reduce
  // the volume error, which comes from the deck's edge fattening into the pool.
  std::vector<std::vector<int>> seen(n);
  for (std::size_t i = 0; i < n; ++i) seen[i] = seen_by(cam, images[i].pose, sparse);
  std::vector<DensePair> pairs;
  for (std::size_t i = 0; i < n; ++i) {
    std::vector<double> depth;
    for (int k : seen[i]) depth.push_back(images[i].pose.cam_from_world_point(sparse[static_cast<std::size_t>(k)]).z());
    const double z = upper_median(depth);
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
      // PatchMatch warps by each plane's homography, so any orientation serves.
      const Eigen::Matrix3d rel = images[j].pose.world_from_cam.transpose() * images[i].pose.world_from_cam;
      if (!pm && (rel.trace() - 1.0) / 2.0 < std::cos(30.0 * std::numbers::pi / 180.0)) continue;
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
    // The best partner, then (partners > 1) the best of those whose base makes more than 60
    // degrees with every partner chosen: the other side along the line, or the next line.
    std::stable_sort(cands.begin(), cands.end(), [](const Candidate& x, const Candidate& y) { return x.score > y.score; });  // ties: the first, as before
    std::vector<Eigen::Vector3d> chosen;
    DensePair multi = none;  // PatchMatch: one map against all its sources
    for (const auto& c : cands) {
      if (static_cast<int>(chosen.size()) >= (pm ? o.pm_sources : o.partners)) break;
      const Eigen::Vector3d dir = (images[static_cast<std::size_t>(c.j)].pose.centre - images[i].pose.centre).normalized();
      if (std::any_of(chosen.begin(), chosen.end(), [&](const Eigen::Vector3d& d) { return d.dot(dir) > 0.5; })) continue;
      chosen.push_back(dir);
      if (pm) {
        if (multi.neighbour < 0) multi.neighbour = c.j, multi.base_m = c.base, multi.overlap = c.overlap;
        multi.sources.push_back(c.j);
        continue;
      }
      DensePair p = none;
      p.neighbour = c.j, p.base_m = c.base, p.overlap = c.overlap;
      pairs.push_back(p);
    }
    if (pm && !chosen.empty()) pairs.push_back(multi);
    if (chosen.empty()) pairs.push_back(none);
  }
  if (std::none_of(pairs.begin(), pairs.end(), [](const DensePair& p) { return p.neighbour >= 0; }))
    throw InputError({}, "dense: no image has a neighbour with enough overlap and base (is the model's scale in metres? are the images oriented?)");

  const cv::Matx33d K(cam.fx_px, 0, cam.cx_px, 0, cam.fy_px, cam.cy_px, 0, 0, 1);
  const cv::Matx<double, 1, 5> D(cam.distortion.k1, cam.distortion.k2, cam.distortion.p1, cam.distortion.p2, cam.distortion.k3);
  const cv::Size size(cam.width_px, cam.height_px);

  // Per pair, the reference's depth map in the pair's rectified frame (a distortion-free pinhole:
  // the rectification rotation R1 after the camera's), z along the rectified axis, NaN unmatched.
  std::vector<DepthMap> maps(pairs.size());
  // PatchMatch: every image undistorted onto one square-pixel pinhole (the mean focal length), so
  // that a plane maps between any two by a homography.
  const double f_pm = 0.5 * (cam.fx_px + cam.fy_px);
  const cv::Matx33d K_pm(f_pm, 0, cam.cx_px, 0, f_pm, cam.cy_px, 0, 0, 1);
  cv::Mat pm_mx, pm_my;
  if (pm) cv::initUndistortRectifyMap(K, D, cv::Matx33d::eye(), K_pm, size, CV_32FC1, pm_mx, pm_my);
  auto undistorted = [&](std::size_t k, cv::Mat* colour) {
    const cv::Mat c = cv::imread(images[k].path.string(), cv::IMREAD_COLOR);
    if (c.empty() || c.size() != size) return cv::Mat();
    cv::Mat u, g;
    cv::remap(c, u, pm_mx, pm_my, cv::INTER_LINEAR);
    cv::cvtColor(u, g, cv::COLOR_BGR2GRAY);
    g.convertTo(g, CV_32F);
    // Detail finer than a pixel that differs from view to view (POV-Ray point-samples a
    // low-contrast surface) is noise to the windows' NCC: smoothed away first where asked
    // (DenseOptions::pm_smoothing_px, off for real images, whose optics band-limit them).
    if (o.pm_smoothing_px > 0) cv::GaussianBlur(g, g, cv::Size(0, 0), o.pm_smoothing_px);
    if (colour) *colour = u;
    return g;
  };
  // Each image's bytes hashed once for the cache keys (an image is the source of several others).
  std::vector<std::uint64_t> hashes(pm && !o.cache_dir.empty() ? n : 0);
  tbb::parallel_for(std::size_t{0}, hashes.size(), [&](std::size_t k) { hashes[k] = fnv1a64(read_file(images[k].path)); });
  auto match_patchmatch = [&](std::size_t q) {
    DensePair& p = pairs[q];
    const auto i = static_cast<std::size_t>(p.reference);
    const Pose& a = images[i].pose;
    cv::Mat colour;
    const cv::Mat ref = undistorted(i, &colour);
    if (ref.empty()) return;  // reported as an image with nothing matched
    // The sources are read only when their maps are not in the cache.
    std::vector<detail::PmSource> sources;
    std::vector<double> bases;
    auto read_sources = [&] {
      for (int j : p.sources) {
        const Pose& b = images[static_cast<std::size_t>(j)].pose;
        detail::PmSource s;
        s.gray = undistorted(static_cast<std::size_t>(j), nullptr);
        if (s.gray.empty()) continue;
        s.R = b.world_from_cam.transpose() * a.world_from_cam;
        s.t = b.world_from_cam.transpose() * (a.centre - b.centre);
        bases.push_back((b.centre - a.centre).norm());
        sources.push_back(std::move(s));
      }
    };
    std::vector<double> zs;
    for (int k : seen[i]) zs.push_back(a.cam_from_world_point(sparse[static_cast<std::size_t>(k)]).z());
    if (o.cache_dir.empty()) read_sources();
    if ((o.cache_dir.empty() && sources.empty()) || p.sources.empty() || zs.size() < 10) return;
    std::sort(zs.begin(), zs.end());
    // The cache key: the images' bytes, the poses and every option the maps depend on.
    std::string key;
    if (!o.cache_dir.empty()) {
      std::string key_text = fmt::format("pm1 {} {} {} {} {} {}\n", f_pm, cam.cx_px, cam.cy_px, o.pm_iterations, o.pm_max_cost, o.min_texture_sd);
      if (o.pm_smoothing_px > 0) key_text += fmt::format("smoothing {}\n", o.pm_smoothing_px);
      if (o.pm_bilateral_sigma > 0) key_text += fmt::format("bilateral {}\n", o.pm_bilateral_sigma);
      key_text += fmt::format("{:016x}\n", hashes[i]);
      for (int j : p.sources) key_text += fmt::format("{:016x}\n", hashes[static_cast<std::size_t>(j)]);
      for (std::size_t k = 0; k <= p.sources.size(); ++k) {
        const Pose& x = k == 0 ? a : images[static_cast<std::size_t>(p.sources[k - 1])].pose;
        for (int e = 0; e < 9; ++e) key_text += fmt::format("{:.17g} ", x.world_from_cam(e / 3, e % 3));
        key_text += fmt::format("{:.17g} {:.17g} {:.17g} {} {}\n", x.centre.x(), x.centre.y(), x.centre.z(), o.pm_stride, zs.size());
      }
      key = fmt::format("{:016x}", fnv1a64(key_text));
    }
    detail::PmOptions po;
    po.min_depth = 0.8 * zs[zs.size() / 100], po.max_depth = 1.25 * zs[zs.size() - 1 - zs.size() / 100];
    po.iterations = o.pm_iterations, po.max_cost = o.pm_max_cost, po.min_texture_sd = o.min_texture_sd;
    po.seed = 0x9d2c5680u + static_cast<std::uint64_t>(i);
    po.stride = o.pm_stride;
    po.bilateral_sigma = o.pm_bilateral_sigma;
    detail::PmResult pr;
    const fs::path cached_depth = o.cache_dir / (key + "_depth.tif"), cached_normal = o.cache_dir / (key + "_normals.tif");
    if (!o.cache_dir.empty() && fs::exists(cached_depth) && fs::exists(cached_normal)) {
      pr.depth = cv::imread(cached_depth.string(), cv::IMREAD_UNCHANGED);
      // Normals as their three components stacked in one single-channel image (a 3-channel float
      // TIFF does not come back from OpenCV in the order it went in).
      const cv::Mat stacked = cv::imread(cached_normal.string(), cv::IMREAD_UNCHANGED);
      if (!pr.depth.empty() && stacked.type() == CV_32F && stacked.rows == 3 * pr.depth.rows && stacked.cols == pr.depth.cols) {
        std::vector<cv::Mat> parts;
        for (int c = 0; c < 3; ++c) parts.push_back(stacked.rowRange(c * pr.depth.rows, (c + 1) * pr.depth.rows));
        cv::merge(parts, pr.normal);
      }
    }
    if (pr.depth.empty() || pr.normal.empty()) {
      if (!o.cache_dir.empty()) read_sources();
      if (sources.empty()) return;
      pr = detail::patchmatch(ref, sources, f_pm, cam.cx_px, cam.cy_px, po);
      if (!o.cache_dir.empty()) {
        // Written under a temporary name and renamed: a killed run leaves no half map for the next.
        fs::create_directories(o.cache_dir);
        std::vector<cv::Mat> parts;
        cv::split(pr.normal, parts);
        cv::Mat stacked;
        cv::vconcat(parts, stacked);
        for (const auto& [path, mat] : {std::pair{cached_depth, pr.depth}, std::pair{cached_normal, stacked}}) {
          const fs::path tmp = path.string() + fmt::format(".tmp{}.tif", q);
          cv::imwrite(tmp.string(), mat);
          fs::rename(tmp, path);
        }
      }
    }
    DepthMap& m = maps[q];
    m.rect_from_world = a.world_from_cam.transpose();
    m.centre = a.centre;
    // Map pixel (i, j) is image pixel (stride i, stride j): the same pinhole with f, cx, cy / stride.
    m.px_scale = po.stride;
    m.f = f_pm / po.stride, m.cx = cam.cx_px / po.stride, m.cy = cam.cy_px / po.stride;
    m.step = o.step_px;
    if (bases.empty())  // read from the cache: the sources' bases from their poses
      for (int j : p.sources) bases.push_back((images[static_cast<std::size_t>(j)].pose.centre - a.centre).norm());
    m.base_m = upper_median(bases);
    m.depth = pr.depth;
    m.normals = pr.normal;
    m.colour = colour;
    p.matched = static_cast<std::size_t>(cv::countNonZero(pr.depth == pr.depth));  // NaN != NaN
  };
  Progress progress(pm ? "images matched densely" : "pairs matched densely", pairs.size(), o.progress);
  tbb::parallel_for(std::size_t{0}, pairs.size(), [&](std::size_t q) {
    DensePair& p = pairs[q];
    const auto i = static_cast<std::size_t>(p.reference);
    if (p.neighbour < 0) {
      progress.advance();
      return;
    }
    const Pose& a = images[i].pose;
    if (pm) {
      match_patchmatch(q);
      progress.advance();
      return;
    }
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
    const short invalid = static_cast<short>((up * p.min_disparity - 1) * 16);
    // SGBM assigns disparities on surfaces without texture too (all costs alike): pixels whose
    // block has less grey-level spread than min_texture_sd carry no match.
    if (o.min_texture_sd > 0) {
      cv::Mat g, mean, sq;
      ga.convertTo(g, CV_32F);
      cv::boxFilter(g, mean, CV_32F, cv::Size(o.block_size, o.block_size));
      cv::boxFilter(g.mul(g), sq, CV_32F, cv::Size(o.block_size, o.block_size));
      disp16.setTo(invalid, sq - mean.mul(mean) < o.min_texture_sd * o.min_texture_sd);
    }
    if (p.vertical) cv::transpose(disp16, disp16);
    DepthMap& m = maps[q];
    m.rect_from_world = R1e * a.world_from_cam.transpose();
    m.centre = a.centre;
    m.f = f, m.cx = P1.at<double>(0, 2), m.cy = P1.at<double>(1, 2);
    m.base_m = p.base_m;
    m.step = o.step_px;
    m.depth = cv::Mat(size, CV_32F, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
    for (int v = 0; v < size.height; ++v)
      for (int u = 0; u < size.width; ++u) {
        const short d16 = disp16.at<short>(v * up, u * up);
        if (d16 <= invalid) continue;
        ++p.matched;
        const double d = d16 / (16.0 * up) - (ca0 - cb0);
        if (!(std::abs(d) > 1e-6)) continue;
        const double z = -tf / d;
        if (z > 0) m.depth.at<float>(v, u) = static_cast<float>(z);
      }
    m.colour = ra;
    progress.advance();
  });
  progress.finish();

  // Depth maps whose reference images share sparse points: the only candidates for each other's
  // consistency checks (a reference's other pairs included: independent matches of its pixels).
  std::vector<std::vector<int>> near(pairs.size());
  {
    std::vector<std::vector<int>> seen_by_point(sparse.size());
    for (std::size_t i = 0; i < n; ++i)
      for (int k : seen[i]) seen_by_point[static_cast<std::size_t>(k)].push_back(static_cast<int>(i));
    std::vector<std::vector<int>> shared(n, std::vector<int>(n, 0));
    for (const auto& list : seen_by_point)
      for (int a : list)
        for (int b : list) ++shared[static_cast<std::size_t>(a)][static_cast<std::size_t>(b)];
    for (std::size_t q = 0; q < pairs.size(); ++q)
      for (std::size_t k = 0; k < pairs.size(); ++k)
        if (k != q && !maps[k].depth.empty() &&
            shared[static_cast<std::size_t>(pairs[q].reference)][static_cast<std::size_t>(pairs[k].reference)] >= 10)
          near[q].push_back(static_cast<int>(k));
  }
  std::vector<char> has_map(n, 0);
  std::vector<std::size_t> first_pair(n, 0);  // pairs of one reference are consecutive
  for (std::size_t q = pairs.size(); q-- > 0;) {
    const auto i = static_cast<std::size_t>(pairs[q].reference);
    first_pair[i] = q;
    if (!maps[q].depth.empty()) has_map[i] = 1;
  }

  struct Part {
    std::vector<Eigen::Vector3d> xyz;
    std::vector<Eigen::Vector3f> normal;
    std::vector<Rgb8> rgb;
    std::vector<float> sigma_pair, sigma, spread;
    std::vector<std::uint8_t> views;
  };
  std::vector<Part> parts(pairs.size());
  const double cos_normal = std::cos(o.max_normal_angle_deg * std::numbers::pi / 180.0);
  Progress fusing("depth maps fused", pairs.size(), o.progress);
  tbb::parallel_for(std::size_t{0}, pairs.size(), [&](std::size_t q) {
    DensePair& p = pairs[q];
    const auto i = static_cast<std::size_t>(p.reference);
    const DepthMap& m = maps[q];
    if (m.depth.empty()) {
      fusing.advance();
      return;
    }
    Part& part = parts[q];
    const Pose& a = images[i].pose;
    struct Vote {
      Eigen::Vector3d x;
      double w;
    };
    std::vector<Vote> votes;
    // Without either test the other views are not looked at (each matched pixel of the nearest image).
    const bool checked = o.min_consistent_views > 0 || o.max_free_space_violations >= 0;
    const std::vector<int> no_views;
    const int stride = static_cast<int>(m.px_scale);
    for (int y = 0; y < m.depth.rows * stride; y += m.step)
      for (int x = 0; x < m.depth.cols * stride; x += m.step) {
        double z = 0.0;
        const Eigen::Vector3d X = m.candidate(x, y, &z);
        if (!X.allFinite()) continue;
        const int u = x / stride, v = y / stride;  // the map pixel
        const double s_i = m.sigma_m(z, o.matching_sigma_px);
        const Eigen::Vector3d n_i = m.normal(u, v, o.normal_window_px);
        if (o.min_consistent_views > 0 && !n_i.allFinite()) continue;
        votes.assign(1, {X, 1.0 / (s_i * s_i)});
        Eigen::Vector3d n_sum = n_i.allFinite() ? n_i : Eigen::Vector3d::Zero();
        int agree = 0;
        const double own = (X.head<2>() - a.centre.head<2>()).squaredNorm();
        bool nearest = true;
        int violations = 0;
        for (int k : checked ? near[q] : no_views) {
          const DepthMap& mk = maps[static_cast<std::size_t>(k)];
          const auto xk = mk.seen(X);
          if (!xk) continue;
          const double dk = mk.z_along(*xk);  // NaN outside the image
          if (!std::isfinite(dk)) continue;
          const double s_k = mk.sigma_m(xk->z, o.matching_sigma_px);
          const double tol = o.consistency_sigmas * std::sqrt(s_i * s_i + s_k * s_k);
          // View k saw beyond X: X lies in space that view found empty (a free-space violation).
          if (dk > xk->z + tol && mk.squarely(*xk)) ++violations;
          if (std::abs(dk - xk->z) > tol) continue;
          const Eigen::Vector3d nk = mk.normal(xk->u, xk->v, o.normal_window_px);
          if (!nk.allFinite() || nk.dot(n_i) < cos_normal) continue;
          ++agree;
          // The same reference's other pair is as near: the first of its pairs keeps the point.
          const double dk2 = (X.head<2>() - mk.centre.head<2>()).squaredNorm();
          if (dk2 < own || (pairs[static_cast<std::size_t>(k)].reference == p.reference && k < static_cast<int>(q))) nearest = false;
          // Along view k's ray to X, at the depth view k measured.
          votes.push_back({mk.centre + (dk / xk->z) * (X - mk.centre), 1.0 / (s_k * s_k)});
          n_sum += nk;
        }
        if (agree < o.min_consistent_views) continue;
        const int allowed = o.violations_below_support && !m.normals.empty() ? std::max(o.max_free_space_violations, agree - 1) : o.max_free_space_violations;
        if (o.max_free_space_violations >= 0 && violations > allowed) continue;
        // One point per place: the reference keeps it when no view that agrees with it is nearer
        // (horizontally). Nearer views that do not agree (occluded there, or mismatched) do not
        // take it away, so a wall's foot is kept by the views that see it.
        if (o.nearest_only && o.min_consistent_views == 0) {  // no fusion: the nearest of all paired views
          for (std::size_t j = 0; j < n && nearest; ++j)
            if (j != i && has_map[j] && (X.head<2>() - images[j].pose.centre.head<2>()).squaredNorm() < own) nearest = false;
          // A pixel the reference's earlier pair matched too is that pair's.
          for (std::size_t k = first_pair[i]; k < q && nearest; ++k)
            if (const auto xk = maps[k].depth.empty() ? std::nullopt : maps[k].seen(X)) nearest = !std::isfinite(maps[k].z_at(xk->u, xk->v));
        }
        if (o.nearest_only && !nearest) continue;
        Eigen::Vector3d mean = Eigen::Vector3d::Zero();
        double w = 0.0;
        for (const auto& vt : votes) mean += vt.w * vt.x, w += vt.w;
        mean /= w;
        double ss = 0.0;
        for (const auto& vt : votes) ss += (vt.x - mean).squaredNorm();
        const cv::Vec3b c = m.colour.at<cv::Vec3b>(y, x);
        part.xyz.push_back(mean);
        part.normal.push_back(n_sum.norm() > 0 ? n_sum.normalized().cast<float>() : Eigen::Vector3f(0, 0, 0));
        part.rgb.push_back(Rgb8{c[2], c[1], c[0]});
        part.sigma_pair.push_back(static_cast<float>(s_i));
        part.sigma.push_back(static_cast<float>(1.0 / std::sqrt(w)));
        part.spread.push_back(static_cast<float>(votes.size() > 1 ? std::sqrt(ss / static_cast<double>(votes.size() - 1)) : 0.0));
        part.views.push_back(static_cast<std::uint8_t>(std::min<std::size_t>(votes.size(), 255)));
      }
    p.kept = part.xyz.size();
    fusing.advance();
  });
  fusing.finish();

  DenseResult r;
  r.pairs = pairs;
  std::size_t total = 0;
  for (const auto& part : parts) total += part.xyz.size();
  if (total == 0) {
    std::size_t matched = 0;
    for (const auto& p : pairs) matched += p.matched;
    throw InputError({}, matched == 0 ? "dense: every depth map is empty (no pixel matched: images without texture, or poses that do not fit them?)"
                                      : fmt::format("dense: {} pixels matched but no point is consistent in {} other views (poses inconsistent "
                                                    "with each other? try --min-views 0)",
                                                    matched, o.min_consistent_views));
  }
  r.cloud.positions.reserve(total);
  r.cloud.colors.reserve(total);
  r.cloud.normals.reserve(total);
  // Added first, referenced after: adding a field may move the others.
  for (const char* name : {"sigma_m", "sigma_depth_m", "spread_m"}) r.cloud.add_field(name, ValueType::Float32);
  r.cloud.add_field("views", ValueType::UInt8);
  r.cloud.add_field("image", ValueType::UInt16);
  auto& sigma = *r.cloud.field("sigma_m");
  auto& sigma_pair = *r.cloud.field("sigma_depth_m");
  auto& spread = *r.cloud.field("spread_m");
  auto& views = *r.cloud.field("views");
  auto& image = *r.cloud.field("image");
  for (std::size_t q = 0; q < pairs.size(); ++q)
    for (std::size_t k = 0; k < parts[q].xyz.size(); ++k) {
      r.cloud.positions.push_back(parts[q].xyz[k]);
      r.cloud.normals.push_back(parts[q].normal[k]);
      r.cloud.colors.push_back(parts[q].rgb[k]);
      sigma.values.push_back(parts[q].sigma[k]);
      sigma_pair.values.push_back(parts[q].sigma_pair[k]);
      spread.values.push_back(parts[q].spread[k]);
      views.values.push_back(parts[q].views[k]);
      image.values.push_back(pairs[q].reference);
    }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

Coverage coverage_of(const PointCloud& cloud, const Polygon& area, double cell_m) {
  if (!(cell_m > 0)) throw InputError({}, fmt::format("coverage: cell size must be > 0 (got {})", cell_m));
  if (const std::string p = area.problem(); !p.empty()) throw InputError({}, "coverage: area: " + p);
  const Bounds2 b = bounds_of(area.outer);
  const double x0 = std::floor(b.min.x() / cell_m) * cell_m, y1 = std::ceil(b.max.y() / cell_m) * cell_m;
  const int w = static_cast<int>(std::ceil((b.max.x() - x0) / cell_m)), h = static_cast<int>(std::ceil((y1 - b.min.y()) / cell_m));
  if (static_cast<double>(w) * h > 4e8) throw InputError({}, fmt::format("coverage: {} x {} cells of {} m is too many", w, h, cell_m));
  Coverage c;
  c.cell_m = cell_m;
  c.counts = Raster::filled(w, h, GeoTransform{x0, y1, cell_m, -cell_m}, cloud.frame);
  for (int r = 0; r < h; ++r)
    for (int col = 0; col < w; ++col)
      if (area.contains(c.counts.transform.cell_center(col, r))) c.counts.at(col, r) = 0.0, ++c.cells;
  for (const auto& p : cloud.positions) {
    const Eigen::Vector2d cr = c.counts.transform.col_row(p.head<2>());
    const int col = static_cast<int>(std::floor(cr.x())), r = static_cast<int>(std::floor(cr.y()));
    if (col < 0 || r < 0 || col >= w || r >= h) continue;
    double& v = c.counts.at(col, r);
    if (std::isnan(v)) continue;
    c.covered += v == 0.0;
    v += 1.0;
  }
  c.fraction = c.cells ? static_cast<double>(c.covered) / static_cast<double>(c.cells) : 0.0;
  cv::Mat holes(h, w, CV_8U, cv::Scalar(0));
  for (int r = 0; r < h; ++r)
    for (int col = 0; col < w; ++col) holes.at<std::uint8_t>(r, col) = c.counts.at(col, r) == 0.0 ? 255 : 0;
  cv::Mat labels, stats, centroids;
  const int regions = cv::connectedComponentsWithStats(holes, labels, stats, centroids, 8, CV_32S);
  c.hole_regions = static_cast<std::size_t>(std::max(0, regions - 1));
  for (int k = 1; k < regions; ++k)
    c.largest_hole_m2 = std::max(c.largest_hole_m2, stats.at<int>(k, cv::CC_STAT_AREA) * cell_m * cell_m);
  return c;
}

ColourRaster orthomosaic(const Raster& dsm, const Camera& cam, const std::vector<DenseImage>& images, ProgressStyle style) {
  if (images.empty()) throw InputError({}, "orthomosaic: no oriented images");
  ColourRaster out;
  out.width = dsm.width, out.height = dsm.height, out.transform = dsm.transform, out.frame = dsm.frame;
  out.rgba.assign(4 * static_cast<std::size_t>(dsm.width) * dsm.height, 0);
  std::vector<cv::Mat> pictures(images.size());
  tbb::parallel_for(std::size_t{0}, images.size(), [&](std::size_t k) {
    pictures[k] = cv::imread(images[k].path.string(), cv::IMREAD_COLOR);
  });
  for (std::size_t k = 0; k < images.size(); ++k)
    if (pictures[k].empty()) throw InputError({images[k].path.string()}, "orthomosaic: not an image OpenCV can read");
  Progress progress("orthomosaic rows", static_cast<std::size_t>(dsm.height), style);
  tbb::parallel_for(0, dsm.height, [&](int row) {
    for (int col = 0; col < dsm.width; ++col) {
      const double z = dsm.at(col, row);
      if (!std::isfinite(z)) continue;
      const Eigen::Vector2d xy = dsm.transform.cell_center(col, row);
      const Eigen::Vector3d X(xy.x(), xy.y(), z);
      int best = -1;
      double best_d2 = std::numeric_limits<double>::infinity();
      Eigen::Vector2d best_px;
      for (std::size_t k = 0; k < images.size(); ++k) {
        const double d2 = (images[k].pose.centre.head<2>() - xy).squaredNorm();
        if (d2 >= best_d2) continue;
        const Eigen::Vector3d pc = images[k].pose.cam_from_world_point(X);
        if (!(pc.z() > 0)) continue;
        const auto px = cam.project(pc);
        if (!px || px->x() < 0 || px->y() < 0 || px->x() > pictures[k].cols - 1 || px->y() > pictures[k].rows - 1) continue;
        best = static_cast<int>(k), best_d2 = d2, best_px = *px;
      }
      if (best < 0) continue;
      cv::Mat patch;
      cv::getRectSubPix(pictures[static_cast<std::size_t>(best)], cv::Size(1, 1), cv::Point2f(static_cast<float>(best_px.x()), static_cast<float>(best_px.y())), patch);
      const cv::Vec3b c = patch.at<cv::Vec3b>(0, 0);
      std::uint8_t* o = &out.rgba[4 * (static_cast<std::size_t>(row) * dsm.width + col)];
      o[0] = c[2], o[1] = c[1], o[2] = c[0], o[3] = 255;
    }
    progress.advance();
  });
  progress.finish();
  return out;
}

}  // namespace pitlab::estimators
