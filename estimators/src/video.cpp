#include "pitlab/estimators/video.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include <cmath>
#include <fmt/format.h>
#include <numbers>

#include "pitlab/core/error.hpp"
#include "pitlab/core/median.hpp"

namespace pitlab::estimators {
namespace {

cv::Mat read_frame(const std::filesystem::path& p, const Camera& cam) {
  cv::Mat g = cv::imread(p.string(), cv::IMREAD_GRAYSCALE);
  if (g.empty()) throw InputError({p.string()}, "not an image OpenCV can read");
  if (g.cols != cam.width_px || g.rows != cam.height_px)
    throw InputError({p.string()}, fmt::format("the frame is {} x {} px but the camera is {} x {} px", g.cols, g.rows, cam.width_px, cam.height_px));
  return g;
}

// Unit ray in camera coordinates of a distorted pixel.
cv::Vec3d ray(const Camera& cam, const cv::Point2f& p) {
  const auto r = cam.ray({p.x, p.y});
  return r ? cv::Vec3d(r->x(), r->y(), r->z()) : cv::Vec3d(0, 0, 1);
}

// Median triangulation angle (degrees) of the correspondences a[k] <-> b[k], rotation compensated;
// -1 when the essential matrix cannot be estimated.
double median_angle_deg(const Camera& cam, const std::vector<cv::Point2f>& a, const std::vector<cv::Point2f>& b, double ransac_px) {
  if (a.size() < 8) return -1;
  std::vector<cv::Point2f> na, nb;
  for (std::size_t k = 0; k < a.size(); ++k) {
    const cv::Vec3d ra = ray(cam, a[k]), rb = ray(cam, b[k]);
    na.emplace_back(static_cast<float>(ra[0] / ra[2]), static_cast<float>(ra[1] / ra[2]));
    nb.emplace_back(static_cast<float>(rb[0] / rb[2]), static_cast<float>(rb[1] / rb[2]));
  }
  cv::Mat mask;
  const cv::Mat e = cv::findEssentialMat(na, nb, cv::Mat::eye(3, 3, CV_64F), cv::RANSAC, 0.999, ransac_px / cam.fx_px, mask);
  if (e.rows != 3 || e.cols != 3) return -1;
  cv::Mat r, t;
  cv::recoverPose(e, na, nb, cv::Mat::eye(3, 3, CV_64F), r, t, mask);
  // x_b = R x_a + t: a ray of frame b in frame a's axes is R^T ray_b.
  std::vector<double> angles;
  for (std::size_t k = 0; k < a.size(); ++k) {
    if (!mask.at<unsigned char>(static_cast<int>(k))) continue;
    const cv::Mat rb = r.t() * cv::Mat(ray(cam, b[k]));
    const cv::Vec3d ra = ray(cam, a[k]);
    const double c = ra[0] * rb.at<double>(0) + ra[1] * rb.at<double>(1) + ra[2] * rb.at<double>(2);
    angles.push_back(std::acos(std::clamp(c, -1.0, 1.0)));
  }
  if (angles.empty()) return -1;
  // The median: robust to the few tracks the RANSAC threshold lets through.
  return upper_median(angles) * 180.0 / std::numbers::pi;
}

}  // namespace

VideoTracks track_video(const std::vector<std::filesystem::path>& frames, const Camera& cam, const KltOptions& o) {
  VideoTracks out;
  if (frames.empty()) return out;
  const cv::Size win(o.window_px, o.window_px);
  const cv::TermCriteria term(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 30, 0.01);
  // Live tracks: position in the previous frame, position in the current keyframe, and the id of
  // the feature in the current keyframe's Features.
  std::vector<cv::Point2f> prev, at_key;
  std::vector<int> key_feature;
  std::size_t at_key_count = 0;  // tracks alive at the current keyframe
  auto new_keyframe = [&](int frame, const cv::Mat& grey, std::vector<cv::Point2f>& pts, std::vector<int>& prev_ids) {
    // The keyframe's features: the surviving tracks first (in order), then new corners away from them.
    Features f;
    f.width_px = grey.cols, f.height_px = grey.rows;
    for (const auto& p : pts) f.xy.emplace_back(p.x, p.y);
    cv::Mat mask(grey.size(), CV_8UC1, cv::Scalar(255));
    for (const auto& p : pts) cv::circle(mask, p, static_cast<int>(o.min_corner_distance_px), cv::Scalar(0), -1);
    const int want = o.max_corners - static_cast<int>(pts.size());
    if (want > 0) {
      std::vector<cv::Point2f> corners;
      cv::goodFeaturesToTrack(grey, corners, want, o.corner_quality, o.min_corner_distance_px, mask, 3, true, 0.04);
      if (!corners.empty())
        cv::cornerSubPix(grey, corners, cv::Size(5, 5), cv::Size(-1, -1), term);
      for (const auto& c : corners) pts.push_back(c), f.xy.emplace_back(c.x, c.y);
    }
    if (f.xy.empty()) throw InputError({frames[static_cast<std::size_t>(frame)].string()}, "no corners to track (a textureless frame?)");
    f.size.assign(f.xy.size(), static_cast<float>(o.window_px));
    f.response.assign(f.xy.size(), 0.0f);
    prev_ids.resize(pts.size());
    for (std::size_t k = 0; k < pts.size(); ++k) prev_ids[k] = static_cast<int>(k);
    out.keyframes.push_back(frame);
    out.features.push_back(std::move(f));
    at_key_count = pts.size();
  };

  Progress progress("frames tracked", frames.size(), o.progress);
  cv::Mat prev_grey = read_frame(frames[0], cam);
  new_keyframe(0, prev_grey, prev, key_feature);
  out.keyframe_angle_deg.push_back(0.0);
  at_key = prev;
  progress.advance();
  for (std::size_t t = 1; t < frames.size(); ++t) {
    const cv::Mat grey = read_frame(frames[t], cam);
    std::vector<cv::Point2f> next, back;
    std::vector<unsigned char> ok, ok_back;
    std::vector<float> err;
    if (!prev.empty()) {
      cv::calcOpticalFlowPyrLK(prev_grey, grey, prev, next, ok, err, win, o.pyramid_levels - 1, term);
      cv::calcOpticalFlowPyrLK(grey, prev_grey, next, back, ok_back, err, win, o.pyramid_levels - 1, term);
    }
    std::vector<cv::Point2f> kept_prev, kept_key;
    std::vector<int> kept_id;
    for (std::size_t k = 0; k < prev.size(); ++k) {
      const bool inside = next[k].x >= 0 && next[k].y >= 0 && next[k].x <= grey.cols - 1 && next[k].y <= grey.rows - 1;
      if (ok[k] && ok_back[k] && inside && cv::norm(back[k] - prev[k]) <= o.max_forward_backward_px)
        kept_prev.push_back(next[k]), kept_key.push_back(at_key[k]), kept_id.push_back(key_feature[k]);
    }
    prev = kept_prev, at_key = kept_key, key_feature = kept_id;
    prev_grey = grey;
    progress.advance();
    const double angle = median_angle_deg(cam, at_key, prev, o.angle_ransac_px);
    // A keyframe once the angle is reached, or when most tracks are lost (the last chance to
    // link the next stretch to this one).
    const bool starving = prev.size() < at_key_count / 4;
    if (angle < o.min_keyframe_angle_deg && !starving) continue;
    if (prev.size() < 8) break;  // lost: nothing links on
    // Verify the keyframe-to-keyframe correspondences: fundamental-matrix RANSAC (seed 003).
    std::vector<unsigned char> inl;
    const cv::Mat F = cv::findFundamentalMat(at_key, prev, cv::FM_RANSAC, o.ransac_px, 0.999, inl);
    PairMatches pm;
    pm.i = static_cast<int>(out.keyframes.size()) - 1, pm.j = static_cast<int>(out.keyframes.size());
    pm.putative = static_cast<int>(prev.size());
    std::vector<cv::Point2f> verified;
    std::vector<int> verified_from;
    for (std::size_t k = 0; k < prev.size(); ++k)
      if (F.rows == 3 && inl[k]) verified.push_back(prev[k]), verified_from.push_back(key_feature[k]);
    if (F.rows == 3)
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) pm.model(r, c) = F.at<double>(r, c);
    std::vector<int> ids;
    prev = verified;
    new_keyframe(static_cast<int>(t), grey, prev, ids);
    for (std::size_t k = 0; k < verified_from.size(); ++k) pm.matches.emplace_back(verified_from[k], static_cast<int>(k));
    out.pairs.push_back(std::move(pm));
    out.keyframe_angle_deg.push_back(angle);
    at_key = prev, key_feature = ids;
  }
  progress.finish();
  // Keyframes two apart, linked through the middle one: twice the angle, so that structure from
  // motion finds an initial pair with a wide enough intersection angle among them.
  const std::size_t consecutive = out.pairs.size();
  for (std::size_t k = 0; k + 1 < consecutive; ++k) {
    std::vector<int> next(out.features[k + 1].xy.size(), -1);
    for (const auto& [b, c] : out.pairs[k + 1].matches) next[static_cast<std::size_t>(b)] = c;
    PairMatches pm;
    pm.i = static_cast<int>(k), pm.j = static_cast<int>(k + 2);
    for (const auto& [a, b] : out.pairs[k].matches)
      if (next[static_cast<std::size_t>(b)] >= 0) pm.matches.emplace_back(a, next[static_cast<std::size_t>(b)]);
    pm.putative = static_cast<int>(pm.matches.size());
    out.pairs.push_back(std::move(pm));
  }
  return out;
}

}  // namespace pitlab::estimators
