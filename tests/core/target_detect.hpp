// Test helper: the centre cross of a rendered checkerboard target, found in the image by OpenCV
// (Harris maximum near the prediction, refined by cornerSubPix) rather than taken from the
// prediction. Pixel coordinates in OpenCV's convention (centre of the top-left pixel at (0, 0)).
#pragma once

#include <opencv2/imgproc.hpp>

#include <Eigen/Core>
#include <cmath>
#include <optional>

namespace pitlab::test {

// `gray` is CV_32F; the search window is (2 search_px + 1) square around `near_px`.
inline std::optional<cv::Point2f> detect_cross(const cv::Mat& gray, const Eigen::Vector2d& near_px, int search_px) {
  const cv::Rect roi(static_cast<int>(std::round(near_px.x())) - search_px, static_cast<int>(std::round(near_px.y())) - search_px,
                     2 * search_px + 1, 2 * search_px + 1);
  if ((roi & cv::Rect(0, 0, gray.cols, gray.rows)) != roi) return std::nullopt;
  cv::Mat response;
  cv::cornerHarris(gray(roi), response, 5, 3, 0.04);
  cv::Point best;
  cv::minMaxLoc(response, nullptr, nullptr, nullptr, &best);
  std::vector<cv::Point2f> corner{cv::Point2f(static_cast<float>(best.x + roi.x), static_cast<float>(best.y + roi.y))};
  cv::cornerSubPix(gray, corner, cv::Size(4, 4), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 100, 1e-4));
  return corner[0];
}

}  // namespace pitlab::test
