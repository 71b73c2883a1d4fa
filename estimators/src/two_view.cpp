#include "pitlab/estimators/two_view.hpp"

#include <opencv2/calib3d.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "pitlab/core/median.hpp"

namespace pitlab::estimators {
namespace {

cv::Matx33d intrinsics(const Camera& c) { return {c.fx_px, 0, c.cx_px, 0, c.fy_px, c.cy_px, 0, 0, 1}; }
cv::Matx<double, 1, 5> distortion(const Camera& c) {
  return {c.distortion.k1, c.distortion.k2, c.distortion.p1, c.distortion.p2, c.distortion.k3};
}

// 3 x 4 projection of normalised coordinates: [R^T | -R^T c].
cv::Matx34d projection(const Pose& p) {
  const Eigen::Matrix3d r = p.world_from_cam.transpose();
  const Eigen::Vector3d t = -r * p.centre;
  cv::Matx34d m;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) m(i, j) = r(i, j);
    m(i, 3) = t(i);
  }
  return m;
}

}  // namespace

std::optional<Eigen::Vector3d> triangulate(const Camera& cam, const Pose& a, const Pose& b, const Eigen::Vector2d& xa,
                                           const Eigen::Vector2d& xb, const TriangulationChecks& checks) {
  const auto ra = cam.ray(xa), rb = cam.ray(xb);
  if (!ra || !rb) return std::nullopt;
  // Normalised image coordinates of the undistorted rays.
  const cv::Mat na = (cv::Mat_<double>(2, 1) << ra->x() / ra->z(), ra->y() / ra->z());
  const cv::Mat nb = (cv::Mat_<double>(2, 1) << rb->x() / rb->z(), rb->y() / rb->z());
  cv::Mat h;
  cv::triangulatePoints(cv::Mat(projection(a)), cv::Mat(projection(b)), na, nb, h);
  if (std::abs(h.at<double>(3)) < 1e-15) return std::nullopt;
  const Eigen::Vector3d p(h.at<double>(0) / h.at<double>(3), h.at<double>(1) / h.at<double>(3), h.at<double>(2) / h.at<double>(3));
  const Eigen::Vector3d pa = a.cam_from_world_point(p), pb = b.cam_from_world_point(p);
  if (pa.z() <= 0 || pb.z() <= 0) return std::nullopt;
  const double cos_angle = (p - a.centre).normalized().dot((p - b.centre).normalized());
  if (std::acos(std::clamp(cos_angle, -1.0, 1.0)) * 180 / std::numbers::pi < checks.min_angle_deg) return std::nullopt;
  const auto qa = cam.project(pa), qb = cam.project(pb);
  if (!qa || !qb || (*qa - xa).norm() > checks.max_reprojection_px || (*qb - xb).norm() > checks.max_reprojection_px)
    return std::nullopt;
  return p;
}

std::optional<TwoViewModel> two_view_model(const Camera& cam, const Features& fa, const Features& fb, const PairMatches& pair,
                                           const TriangulationChecks& checks, int min_points) {
  if (pair.matches.size() < 8) return std::nullopt;
  std::vector<cv::Point2f> pa, pb;
  for (const auto& [i, j] : pair.matches) {
    pa.emplace_back(fa.xy[static_cast<std::size_t>(i)].x(), fa.xy[static_cast<std::size_t>(i)].y());
    pb.emplace_back(fb.xy[static_cast<std::size_t>(j)].x(), fb.xy[static_cast<std::size_t>(j)].y());
  }
  std::vector<cv::Point2f> ua, ub;
  cv::undistortPoints(pa, ua, intrinsics(cam), distortion(cam));
  cv::undistortPoints(pb, ub, intrinsics(cam), distortion(cam));
  // RANSAC (USAC) for the inliers, then E re-estimated from all of them by the linear 8-point
  // method in normalised coordinates (Hartley & Zisserman 11.1) and projected onto the essential
  // manifold (singular values 1, 1, 0): a RANSAC model is a minimal sample's, several times noisier.
  std::vector<unsigned char> mask;
  const cv::Mat e0 = cv::findEssentialMat(ua, ub, cv::Mat::eye(3, 3, CV_64F), cv::USAC_ACCURATE, 0.999, 3.0 / cam.fx_px, mask);
  if (e0.rows != 3) return std::nullopt;
  std::vector<cv::Point2f> ia, ib;
  std::vector<std::pair<int, int>> inlier_matches;
  for (std::size_t k = 0; k < mask.size(); ++k)
    if (mask[k]) ia.push_back(ua[k]), ib.push_back(ub[k]), inlier_matches.push_back(pair.matches[k]);
  if (ia.size() < 8) return std::nullopt;
  cv::Mat f = cv::findFundamentalMat(ia, ib, cv::FM_8POINT);
  if (f.rows != 3) return std::nullopt;
  cv::Mat w, u, vt, r, t;
  cv::SVD::compute(f, w, u, vt);
  const cv::Mat e = u * cv::Mat::diag((cv::Mat_<double>(3, 1) << 1, 1, 0)) * vt;
  ua = ia, ub = ib;
  cv::recoverPose(e, ua, ub, cv::Mat::eye(3, 3, CV_64F), r, t);
  // recoverPose gives x_b = R x_a + t (camera b from camera a).
  Eigen::Matrix3d rb;
  Eigen::Vector3d tb;
  for (int i = 0; i < 3; ++i) {
    tb(i) = t.at<double>(i);
    for (int j = 0; j < 3; ++j) rb(i, j) = r.at<double>(i, j);
  }
  TwoViewModel m;
  m.b.world_from_cam = rb.transpose();
  m.b.centre = -rb.transpose() * tb.normalized();
  std::vector<double> angles;
  for (std::size_t k = 0; k < inlier_matches.size(); ++k) {
    const auto& [i, j] = inlier_matches[k];
    const auto p = triangulate(cam, m.a, m.b, fa.xy[static_cast<std::size_t>(i)].cast<double>(),
                               fb.xy[static_cast<std::size_t>(j)].cast<double>(), checks);
    if (!p) continue;
    m.points.push_back(*p);
    m.matches.push_back(inlier_matches[k]);
    angles.push_back(std::acos(std::clamp((*p - m.a.centre).normalized().dot((*p - m.b.centre).normalized()), -1.0, 1.0)) * 180 /
                     std::numbers::pi);
  }
  if (static_cast<int>(m.points.size()) < min_points) return std::nullopt;
  m.median_angle_deg = upper_median(angles);
  return m;
}

}  // namespace pitlab::estimators
