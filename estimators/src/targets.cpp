#include "pitlab/estimators/targets.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>

#include "pitlab/core/error.hpp"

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

std::optional<TargetObservation> measure_target(const cv::Mat& grey, const Eigen::Vector2d& predicted, double radius_px,
                                                const TargetOptions& o) {
  if (radius_px < o.min_radius_px) return std::nullopt;
  const double search = o.search_fraction * radius_px;
  // The region holding the search window and the whole target around any point of it.
  const int half = static_cast<int>(std::ceil(search + radius_px)) + 2;
  const cv::Rect roi(static_cast<int>(std::lround(predicted.x())) - half, static_cast<int>(std::lround(predicted.y())) - half, 2 * half + 1,
                     2 * half + 1);
  if ((roi & cv::Rect(0, 0, grey.cols, grey.rows)) != roi) return std::nullopt;
  cv::Mat patch, smooth, dxx, dyy, dxy;
  grey(roi).convertTo(patch, CV_32F);
  cv::GaussianBlur(patch, smooth, cv::Size(0, 0), std::max(1.0, radius_px / 3));
  cv::Sobel(smooth, dxx, CV_32F, 2, 0, 3);
  cv::Sobel(smooth, dyy, CV_32F, 0, 2, 3);
  cv::Sobel(smooth, dxy, CV_32F, 1, 1, 3);
  // The saddle: the most negative det(H) within the search radius of the prediction.
  const Eigen::Vector2d local = predicted - Eigen::Vector2d(roi.x, roi.y);
  double best = 0.0;
  cv::Point2f at(-1, -1);
  for (int y = 0; y < patch.rows; ++y)
    for (int x = 0; x < patch.cols; ++x) {
      if ((Eigen::Vector2d(x, y) - local).norm() > search) continue;
      const double det = dxx.at<float>(y, x) * dyy.at<float>(y, x) - dxy.at<float>(y, x) * dxy.at<float>(y, x);
      if (det < best) best = det, at = cv::Point2f(static_cast<float>(x), static_cast<float>(y));
    }
  if (at.x < 0) return std::nullopt;
  std::vector<cv::Point2f> corner{at};
  const int win = std::max(2, static_cast<int>(std::lround(radius_px / 2)));
  cv::cornerSubPix(patch, corner, cv::Size(win, win), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-3));
  const Eigen::Vector2d centre(corner[0].x, corner[0].y);
  if ((centre - local).norm() > search + 1.0) return std::nullopt;
  // The circle profile must be a checkerboard's square wave.
  constexpr int kSamples = 48;
  std::vector<double> profile(kSamples);
  std::complex<double> h1 = 0, h2 = 0;
  double mean = 0.0;
  for (int k = 0; k < kSamples; ++k) {
    const double th = 2 * std::numbers::pi * k / kSamples;
    profile[static_cast<std::size_t>(k)] = sample(patch, centre.x() + 0.5 * radius_px * std::cos(th), centre.y() + 0.5 * radius_px * std::sin(th));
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
  ob.pixel = centre + Eigen::Vector2d(roi.x, roi.y);
  ob.predicted = predicted;
  ob.harmonic_share = share(h2);
  if (ob.harmonic_share < o.min_harmonic_share || share(h1) > o.max_first_harmonic_share || contrast < o.min_contrast) return std::nullopt;
  return ob;
}

std::vector<TargetObservation> measure_targets(const std::vector<std::filesystem::path>& images, const std::vector<std::optional<Pose>>& poses,
                                               const Camera& camera, const std::vector<TargetPoint>& targets, const TargetOptions& o) {
  std::vector<std::vector<TargetObservation>> per_image(images.size());
  tbb::parallel_for(std::size_t{0}, images.size(), [&](std::size_t i) {
    if (i >= poses.size() || !poses[i]) return;
    cv::Mat grey;
    for (const auto& t : targets) {
      const Eigen::Vector3d pc = poses[i]->cam_from_world_point(t.position);
      const auto px = camera.project(pc);
      if (!px) continue;
      const double radius = 0.5 * o.target_diameter_m * o.model_units_per_m * camera.fx_px / pc.z();
      if (px->x() < radius || px->y() < radius || px->x() > camera.width_px - 1 - radius || px->y() > camera.height_px - 1 - radius) continue;
      if (grey.empty()) {
        grey = cv::imread(images[i].string(), cv::IMREAD_GRAYSCALE);
        if (grey.empty()) throw InputError({images[i].string()}, "not an image OpenCV can read");
      }
      TargetOptions oi = o;
      const double search_px = std::max(o.search_fraction * radius, 3.0 * o.position_sigma_m * o.model_units_per_m * camera.fx_px / pc.z());
      oi.search_fraction = search_px / radius;
      if (auto ob = measure_target(grey, *px, radius, oi)) {
        ob->id = t.id;
        ob->image = static_cast<int>(i);
        per_image[i].push_back(*ob);
      }
    }
  });
  std::vector<TargetObservation> out;
  for (auto& v : per_image) out.insert(out.end(), v.begin(), v.end());
  return out;
}

}  // namespace pitlab::estimators
