#include "pitlab/estimators/targets.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>

#include "pitlab/core/error.hpp"
#include "pitlab/core/median.hpp"

namespace pitlab::estimators {
namespace {

// Bilinear sample of a CV_32F image.
float sample(const cv::Mat& img, double x, double y) {
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  const float fx = static_cast<float>(x - x0), fy = static_cast<float>(y - y0);
  auto at = [&](int xx, int yy) { return img.at<float>(std::clamp(yy, 0, img.rows - 1), std::clamp(xx, 0, img.cols - 1)); };
  return (1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x0 + 1, y0)) + fy * ((1 - fx) * at(x0, y0 + 1) + fx * at(x0 + 1, y0 + 1));
}

}  // namespace

namespace {

// The circle-profile test of a saddle at `centre` (patch pixels) on the circle of `at` x the
// imaged radius: a checkerboard's square wave. Returns the observation and the profile's quartile
// contrast.
std::optional<std::pair<TargetObservation, double>> checkerboard_at(const cv::Mat& patch, const Eigen::Vector2d& centre, double radius_px,
                                                                    const TargetOptions& o, double at = 0.5) {
  constexpr int kSamples = 48;
  std::vector<double> profile(kSamples);
  std::complex<double> h1 = 0, h2 = 0;
  double mean = 0.0;
  for (int k = 0; k < kSamples; ++k) {
    const double th = 2 * std::numbers::pi * k / kSamples;
    profile[static_cast<std::size_t>(k)] = sample(patch, centre.x() + at * radius_px * std::cos(th), centre.y() + at * radius_px * std::sin(th));
    mean += profile[static_cast<std::size_t>(k)] / kSamples;
  }
  double var = 0.0;
  for (int k = 0; k < kSamples; ++k) {
    const double v = profile[static_cast<std::size_t>(k)] - mean, th = 2 * std::numbers::pi * k / kSamples;
    var += v * v / kSamples;
    h1 += v * std::polar(1.0, -th);
    h2 += v * std::polar(1.0, -2 * th);
  }
  if (var <= 0) return std::nullopt;
  // A harmonic of amplitude a holds a^2 / 2 of the variance; a = 2 |sum| / N.
  auto share = [&](std::complex<double> h) { return std::pow(2 * std::abs(h) / kSamples, 2) / 2 / var; };
  std::vector<double> sorted = profile;
  std::sort(sorted.begin(), sorted.end());
  const double contrast = sorted[3 * kSamples / 4] - sorted[kSamples / 4];
  TargetObservation ob;
  ob.pixel = centre;
  ob.harmonic_share = share(h2);
  if (ob.harmonic_share < o.min_harmonic_share || share(h1) > o.max_first_harmonic_share || contrast < o.min_contrast) return std::nullopt;
  return std::make_pair(ob, contrast);
}

}  // namespace

std::optional<TargetObservation> measure_target(const cv::Mat& grey, const Eigen::Vector2d& predicted, double radius_px,
                                                const TargetOptions& o) {
  if (radius_px < o.min_radius_px) return std::nullopt;
  const double search = o.search_fraction * radius_px;
  // The region holding the search window and the whole target around any point of it, cut to the
  // image: a wide window (camera positions known to metres) reaches past the frame.
  const int half = static_cast<int>(std::ceil(search + radius_px)) + 2;
  const cv::Rect roi = cv::Rect(static_cast<int>(std::lround(predicted.x())) - half, static_cast<int>(std::lround(predicted.y())) - half,
                                2 * half + 1, 2 * half + 1) &
                       cv::Rect(0, 0, grey.cols, grey.rows);
  if (roi.width < 3 || roi.height < 3) return std::nullopt;
  cv::Mat patch, smooth, dxx, dyy, dxy;
  grey(roi).convertTo(patch, CV_32F);
  cv::GaussianBlur(patch, smooth, cv::Size(0, 0), std::max(1.0, radius_px / 3));
  cv::Sobel(smooth, dxx, CV_32F, 2, 0, 3);
  cv::Sobel(smooth, dyy, CV_32F, 0, 2, 3);
  cv::Sobel(smooth, dxy, CV_32F, 1, 1, 3);
  // Saddle candidates: local minima of det(H) < 0 within the search radius of the prediction whose
  // whole disc is in the patch, the strongest few. Of those whose circle profiles at half and at
  // 0.8 of the radius are a checkerboard's (a texture saddle is rarely one over the target's whole
  // size) and whose contrast is at least 0.8 of the best one's (black on white: texture saddles
  // fall short of it, a neighbouring target does not), the nearest the prediction is the target:
  // in the default window (0.6 radius) there is one candidate, the strongest saddle; in a wide one
  // (predictions metres off) neither the texture's saddles nor a neighbouring target, further away
  // than this one, take its place.
  const cv::Mat det = dxx.mul(dyy) - dxy.mul(dxy);
  cv::Mat lowest;
  const int nms = std::max(1, static_cast<int>(std::lround(radius_px / 2)));
  cv::erode(det, lowest, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * nms + 1, 2 * nms + 1)));
  const Eigen::Vector2d local = predicted - Eigen::Vector2d(roi.x, roi.y);
  std::vector<std::pair<float, cv::Point>> candidates;
  const int margin = static_cast<int>(std::ceil(radius_px));
  for (int y = margin; y < patch.rows - margin; ++y)
    for (int x = margin; x < patch.cols - margin; ++x) {
      const float d = det.at<float>(y, x);
      if (d < 0 && d == lowest.at<float>(y, x) && (Eigen::Vector2d(x, y) - local).norm() <= search) candidates.emplace_back(d, cv::Point(x, y));
    }
  std::sort(candidates.begin(), candidates.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  constexpr std::size_t kMaxCandidates = 24;
  if (candidates.size() > kMaxCandidates) candidates.resize(kMaxCandidates);
  const int win = std::max(2, static_cast<int>(std::lround(radius_px / 2)));
  std::vector<std::pair<TargetObservation, double>> passed;
  double top_contrast = 0.0;
  for (const auto& [strength, at] : candidates) {
    std::vector<cv::Point2f> corner{cv::Point2f(static_cast<float>(at.x), static_cast<float>(at.y))};
    cv::cornerSubPix(patch, corner, cv::Size(win, win), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-3));
    const Eigen::Vector2d centre(corner[0].x, corner[0].y);
    if ((centre - local).norm() > search + 1.0) continue;
    if (auto found = checkerboard_at(patch, centre, radius_px, o); found && checkerboard_at(patch, centre, radius_px, o, 0.8)) {
      top_contrast = std::max(top_contrast, found->second);
      passed.push_back(*found);
    }
  }
  std::optional<TargetObservation> best;
  for (const auto& [ob, contrast] : passed)
    if (contrast >= 0.8 * top_contrast && (!best || (ob.pixel - local).norm() < (best->pixel - local).norm())) best = ob;
  if (best) {
    best->pixel += Eigen::Vector2d(roi.x, roi.y);
    best->predicted = predicted;
  }
  return best;
}

namespace {

// One pass over all images: each target predicted from the poses (its position moved by `shift`,
// in the poses' frame) and searched within max(default window, 3 sigma_m). Also returns, per
// observation, the offset of the measured from the predicted centre on the ground, in the poses'
// frame (the pixel offset at the target's depth, rotated out of the camera).
std::vector<std::pair<TargetObservation, Eigen::Vector3d>> measure_pass(const std::vector<std::filesystem::path>& images,
                                                                       const std::vector<std::optional<Pose>>& poses, const Camera& camera,
                                                                       const std::vector<TargetPoint>& targets, const TargetOptions& o,
                                                                       const Eigen::Vector3d& shift, double sigma_m) {
  std::vector<std::vector<std::pair<TargetObservation, Eigen::Vector3d>>> per_image(images.size());
  tbb::parallel_for(std::size_t{0}, images.size(), [&](std::size_t i) {
    if (i >= poses.size() || !poses[i]) return;
    cv::Mat grey;
    for (const auto& t : targets) {
      const Eigen::Vector3d pc = poses[i]->cam_from_world_point(t.position + shift);
      const auto px = camera.project(pc);
      if (!px) continue;
      const double radius = 0.5 * o.target_diameter_m * o.model_units_per_m * camera.fx_px / pc.z();
      if (px->x() < radius || px->y() < radius || px->x() > camera.width_px - 1 - radius || px->y() > camera.height_px - 1 - radius) continue;
      if (grey.empty()) {
        grey = cv::imread(images[i].string(), cv::IMREAD_GRAYSCALE);
        if (grey.empty()) throw InputError({images[i].string()}, "not an image OpenCV can read");
      }
      TargetOptions oi = o;
      const double search_px = std::max(o.search_fraction * radius, 3.0 * sigma_m * o.model_units_per_m * camera.fx_px / pc.z());
      oi.search_fraction = search_px / radius;
      if (auto ob = measure_target(grey, *px, radius, oi)) {
        ob->id = t.id;
        ob->image = static_cast<int>(i);
        const Eigen::Vector2d d = ob->pixel - *px;
        const Eigen::Vector3d ground = poses[i]->world_from_cam * Eigen::Vector3d(d.x() * pc.z() / camera.fx_px, d.y() * pc.z() / camera.fy_px, 0.0);
        per_image[i].emplace_back(*ob, ground);
      }
    }
  });
  std::vector<std::pair<TargetObservation, Eigen::Vector3d>> out;
  for (auto& v : per_image) out.insert(out.end(), v.begin(), v.end());
  return out;
}

}  // namespace

std::vector<TargetObservation> measure_targets(const std::vector<std::filesystem::path>& images, const std::vector<std::optional<Pose>>& poses,
                                               const Camera& camera, const std::vector<TargetPoint>& targets, const TargetOptions& o) {
  auto first = measure_pass(images, poses, camera, targets, o, Eigen::Vector3d::Zero(), o.position_sigma_m);
  std::vector<TargetObservation> out;
  // A frame known to metres (position_sigma_m): its error is mostly one shift of the whole block,
  // so the median ground offset of the first pass's detections estimates it, robust to those that
  // took a neighbouring target or a texture saddle inside the wide window; a second pass
  // predicts every target moved by it, in a window of 3 x the offsets' robust spread about it.
  constexpr std::size_t kMinForShift = 5;
  const bool wide = 3 * o.position_sigma_m > o.search_fraction * o.target_diameter_m / 2;  // wider than the default window
  if (wide && first.size() >= kMinForShift) {
    Eigen::Vector3d shift;
    std::vector<double> spread;
    for (int a = 0; a < 3; ++a) {
      std::vector<double> v;
      for (const auto& f : first) v.push_back(f.second(a));
      shift(a) = upper_median(v);
    }
    for (const auto& f : first) spread.push_back((f.second - shift).head<2>().norm());
    // Per-axis sigma of the horizontal offsets from their median distance (Rayleigh: median =
    // sigma sqrt(2 ln 2)), in metres.
    const double sigma = upper_median(spread) / std::sqrt(2 * std::log(2.0)) / o.model_units_per_m;
    first = measure_pass(images, poses, camera, targets, o, shift, std::min(sigma, o.position_sigma_m));
  }
  for (const auto& f : first) out.push_back(f.first);
  return out;
}

}  // namespace pitlab::estimators
