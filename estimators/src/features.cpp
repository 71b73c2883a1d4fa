#include "pitlab/estimators/features.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/flann.hpp>
#include <opencv2/flann/random.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <fmt/format.h>
#include <fstream>
#include <map>
#include <mutex>
#include <numeric>
#include <sstream>

#include "pitlab/core/atomic_file.hpp"
#include "pitlab/core/error.hpp"
#include "pitlab/core/rng.hpp"

namespace pitlab::estimators {
namespace fs = std::filesystem;
namespace {

cv::Ptr<cv::Feature2D> detector(const FeatureOptions& o) {
  switch (o.type) {
    case FeatureType::Orb: return cv::ORB::create(3 * o.max_features);
    case FeatureType::Akaze: return cv::AKAZE::create();
    case FeatureType::Sift: break;
  }
  return cv::SIFT::create(3 * o.max_features);
}

const char* name(FeatureType t) { return t == FeatureType::Sift ? "sift" : t == FeatureType::Orb ? "orb" : "akaze"; }

// A cached feature file, or nullopt when it is missing, short or damaged (then recomputed).
std::optional<Features> read_cache(const fs::path& path) {
  std::ifstream c(path, std::ios::binary);
  if (!c) return std::nullopt;
  std::int32_t n = 0, rows = 0, cols = 0, type = 0, width = 0, height = 0;
  c.read(reinterpret_cast<char*>(&n), 4).read(reinterpret_cast<char*>(&rows), 4).read(reinterpret_cast<char*>(&cols), 4);
  c.read(reinterpret_cast<char*>(&type), 4).read(reinterpret_cast<char*>(&width), 4).read(reinterpret_cast<char*>(&height), 4);
  if (!c || n < 0 || n > (1 << 24) || rows != n || cols < 0 || cols > 4096) return std::nullopt;
  Features f;
  f.width_px = width, f.height_px = height;
  f.xy.resize(static_cast<std::size_t>(n));
  f.size.resize(static_cast<std::size_t>(n));
  f.response.resize(static_cast<std::size_t>(n));
  f.descriptors.create(rows, cols, type);
  c.read(reinterpret_cast<char*>(f.xy.data()), static_cast<std::streamsize>(n * sizeof(Eigen::Vector2f)));
  c.read(reinterpret_cast<char*>(f.size.data()), static_cast<std::streamsize>(n * sizeof(float)));
  c.read(reinterpret_cast<char*>(f.response.data()), static_cast<std::streamsize>(n * sizeof(float)));
  c.read(reinterpret_cast<char*>(f.descriptors.data), static_cast<std::streamsize>(f.descriptors.total() * f.descriptors.elemSize()));
  if (!c) return std::nullopt;
  return f;
}

}  // namespace

Features detect_features(const cv::Mat& image, const FeatureOptions& o) {
  cv::Mat grey;
  if (image.channels() == 3) cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  else grey = image;
  std::vector<cv::KeyPoint> kp;
  detector(o)->detect(grey, kp);
  // Grid bucketing: the strongest per cell first, then the strongest of the rest.
  std::vector<std::size_t> order(kp.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return kp[a].response > kp[b].response; });
  const int g = std::max(1, o.grid);
  const std::size_t per_cell = static_cast<std::size_t>(std::max(1, o.max_features / (g * g)));
  std::vector<std::size_t> used(static_cast<std::size_t>(g * g), 0);
  std::vector<bool> keep(kp.size(), false);
  std::size_t kept = 0;
  for (std::size_t idx : order) {
    const int cx = std::clamp(static_cast<int>(kp[idx].pt.x * g / grey.cols), 0, g - 1);
    const int cy = std::clamp(static_cast<int>(kp[idx].pt.y * g / grey.rows), 0, g - 1);
    auto& u = used[static_cast<std::size_t>(cy * g + cx)];
    if (u < per_cell && kept < static_cast<std::size_t>(o.max_features)) keep[idx] = true, ++u, ++kept;
  }
  for (std::size_t idx : order)
    if (!keep[idx] && kept < static_cast<std::size_t>(o.max_features)) keep[idx] = true, ++kept;
  std::vector<cv::KeyPoint> selected;
  for (std::size_t idx : order)
    if (keep[idx]) selected.push_back(kp[idx]);
  Features f;
  f.width_px = grey.cols, f.height_px = grey.rows;
  detector(o)->compute(grey, selected, f.descriptors);
  // OpenCV's SIFT (4.6) detects on the image upsampled 2x (its first octave) and halves the
  // coordinates without undoing the half-pixel shift of the upsampling (INTER_LINEAR maps pixel i
  // of the doubled image to i / 2 - 0.25): every keypoint is 0.25 px right of and below its true
  // position (measured on synthetic blobs in features_test). Uncorrected, it shifts a block
  // flown in alternate directions line by line. AKAZE measures unbiased.
  const float shift = o.type == FeatureType::Sift ? 0.25f : 0.0f;
  for (const auto& k : selected) {
    f.xy.emplace_back(k.pt.x - shift, k.pt.y - shift);
    f.size.push_back(k.size);
    f.response.push_back(k.response);
  }
  return f;
}

Features image_features(const fs::path& image, const FeatureOptions& o, const fs::path& cache_dir) {
  std::ifstream in(image, std::ios::binary);
  if (!in) throw InputError({image.string()}, "cannot open the image");
  std::ostringstream bytes;
  bytes << in.rdbuf();
  const std::string data = bytes.str();
  const std::string key =
      fmt::format("{:016x}", fnv1a64(data + fmt::format("|{}|{}|{}|v3", name(o.type), o.max_features, o.grid)));
  const fs::path cached = cache_dir / (key + ".feat");
  if (!cache_dir.empty())
    if (auto f = read_cache(cached)) return *f;
  const std::vector<unsigned char> buf(data.begin(), data.end());
  const cv::Mat img = cv::imdecode(buf, cv::IMREAD_GRAYSCALE);
  if (img.empty()) throw InputError({image.string()}, "not an image OpenCV can read");
  Features f = detect_features(img, o);
  if (f.xy.empty()) throw InputError({image.string()}, "no features found (a textureless image?)");
  if (cache_dir.empty()) return f;
  fs::create_directories(cache_dir);
  AtomicOutput out(cached);
  {
    std::ofstream c(out.temp_path(), std::ios::binary);
    const std::int32_t n = static_cast<std::int32_t>(f.xy.size()), rows = f.descriptors.rows, cols = f.descriptors.cols,
                       type = f.descriptors.type(), width = f.width_px, height = f.height_px;
    c.write(reinterpret_cast<const char*>(&n), 4).write(reinterpret_cast<const char*>(&rows), 4);
    c.write(reinterpret_cast<const char*>(&cols), 4).write(reinterpret_cast<const char*>(&type), 4);
    c.write(reinterpret_cast<const char*>(&width), 4).write(reinterpret_cast<const char*>(&height), 4);
    c.write(reinterpret_cast<const char*>(f.xy.data()), static_cast<std::streamsize>(n * sizeof(Eigen::Vector2f)));
    c.write(reinterpret_cast<const char*>(f.size.data()), static_cast<std::streamsize>(n * sizeof(float)));
    c.write(reinterpret_cast<const char*>(f.response.data()), static_cast<std::streamsize>(n * sizeof(float)));
    const cv::Mat d = f.descriptors.isContinuous() ? f.descriptors : f.descriptors.clone();
    c.write(reinterpret_cast<const char*>(d.data), static_cast<std::streamsize>(d.total() * d.elemSize()));
  }
  out.commit();
  return f;
}

std::vector<std::pair<int, int>> exhaustive_pairs(int n) {
  std::vector<std::pair<int, int>> out;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) out.emplace_back(i, j);
  return out;
}

std::vector<std::pair<int, int>> nearby_pairs(const std::vector<Eigen::Vector3d>& p, double d) {
  std::vector<std::pair<int, int>> out;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j)
      if ((p[i] - p[j]).head<2>().norm() < d) out.emplace_back(static_cast<int>(i), static_cast<int>(j));
  return out;
}

std::vector<std::pair<int, int>> sequential_pairs(int n, int window) {
  std::vector<std::pair<int, int>> out;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j <= std::min(n - 1, i + window); ++j) out.emplace_back(i, j);
  return out;
}

namespace {

// Best match of each row of q in t that passes the ratio test; -1 where none does.
std::vector<int> ratio_matches(const cv::Mat& q, const cv::Mat& t, double ratio) {
  std::vector<std::vector<cv::DMatch>> knn;
  cv::FlannBasedMatcher m = q.type() == CV_32F
                                ? cv::FlannBasedMatcher(cv::makePtr<cv::flann::KDTreeIndexParams>(4), cv::makePtr<cv::flann::SearchParams>(64))
                                : cv::FlannBasedMatcher(cv::makePtr<cv::flann::LshIndexParams>(12, 20, 2), cv::makePtr<cv::flann::SearchParams>(64));
  m.add(std::vector<cv::Mat>{t});
  {
    // FLANN's randomised trees draw from std::rand(), one generator for all threads: built one at
    // a time from a seed of the descriptors themselves, the index does not depend on the
    // scheduling (reproducible runs).
    static std::mutex build;
    const std::lock_guard<std::mutex> lock(build);
    const cv::Mat c = t.isContinuous() ? t : t.clone();
    cvflann::seed_random(static_cast<unsigned>(fnv1a64(std::string_view(reinterpret_cast<const char*>(c.data), c.total() * c.elemSize()))));
    m.train();
  }
  m.knnMatch(q, knn, 2);
  std::vector<int> best(static_cast<std::size_t>(q.rows), -1);
  for (const auto& k : knn)
    if (k.size() == 2 && k[0].distance < ratio * k[1].distance) best[static_cast<std::size_t>(k[0].queryIdx)] = k[0].trainIdx;
  return best;
}

}  // namespace

PairMatches match_pair(const Features& a, const Features& b, const MatchOptions& o, const std::optional<Camera>& camera, int i,
                       int j) {
  PairMatches out;
  out.i = i, out.j = j;
  if (a.xy.size() < 2 || b.xy.size() < 2) return out;
  const std::vector<int> ab = ratio_matches(a.descriptors, b.descriptors, o.ratio);
  const std::vector<int> ba = o.mutual ? ratio_matches(b.descriptors, a.descriptors, o.ratio) : std::vector<int>();
  std::vector<std::pair<int, int>> putative;
  for (std::size_t k = 0; k < ab.size(); ++k)
    if (ab[k] >= 0 && (!o.mutual || ba[static_cast<std::size_t>(ab[k])] == static_cast<int>(k)))
      putative.emplace_back(static_cast<int>(k), ab[k]);
  return verify_matches(a, b, std::move(putative), o, camera, i, j);
}

PairMatches verify_matches(const Features& a, const Features& b, std::vector<std::pair<int, int>> putative, const MatchOptions& o,
                           const std::optional<Camera>& camera, int i, int j) {
  PairMatches out;
  out.i = i, out.j = j;
  out.putative = static_cast<int>(putative.size());
  if (static_cast<int>(putative.size()) < std::max(8, o.min_inliers)) return out;
  std::vector<cv::Point2f> pa, pb;
  for (const auto& [x, y] : putative) {
    pa.emplace_back(a.xy[static_cast<std::size_t>(x)].x(), a.xy[static_cast<std::size_t>(x)].y());
    pb.emplace_back(b.xy[static_cast<std::size_t>(y)].x(), b.xy[static_cast<std::size_t>(y)].y());
  }
  std::vector<unsigned char> mask;
  cv::Mat model;
  // OpenCV's RANSAC draws from cv::theRNG(), a per-thread generator whose state would depend on
  // which pairs the thread verified before: seeded from the pair, the result does not depend on
  // the scheduling (reproducible runs).
  cv::theRNG().state = 0x9E3779B97F4A7C15ULL ^ (static_cast<std::uint64_t>(i) << 32 | static_cast<std::uint32_t>(j));
  if (camera) {
    const cv::Matx33d k(camera->fx_px, 0, camera->cx_px, 0, camera->fy_px, camera->cy_px, 0, 0, 1);
    const cv::Matx<double, 1, 5> dist(camera->distortion.k1, camera->distortion.k2, camera->distortion.p1, camera->distortion.p2,
                                      camera->distortion.k3);
    std::vector<cv::Point2f> ua, ub;
    cv::undistortPoints(pa, ua, k, dist);
    cv::undistortPoints(pb, ub, k, dist);
    // Normalised coordinates: the pixel threshold over the focal length.
    model = cv::findEssentialMat(ua, ub, cv::Mat::eye(3, 3, CV_64F), cv::RANSAC, o.confidence, o.ransac_px / camera->fx_px, mask);
    out.essential = true;
  } else {
    model = cv::findFundamentalMat(pa, pb, cv::FM_RANSAC, o.ransac_px, o.confidence, mask);
  }
  if (model.rows != 3 || model.cols != 3) return out;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out.model(r, c) = model.at<double>(r, c);
  std::vector<std::pair<int, int>> inliers;
  for (std::size_t k = 0; k < putative.size(); ++k)
    if (mask[k]) inliers.push_back(putative[k]);
  if (static_cast<int>(inliers.size()) >= o.min_inliers) out.matches = std::move(inliers);
  return out;
}

std::vector<Track> build_tracks(const std::vector<PairMatches>& pairs, const std::vector<int>& counts, int min_length) {
  std::vector<int> offset(counts.size() + 1, 0);
  for (std::size_t i = 0; i < counts.size(); ++i) offset[i + 1] = offset[i] + counts[i];
  std::vector<int> parent(static_cast<std::size_t>(offset.back()));
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int x) {
    while (parent[static_cast<std::size_t>(x)] != x) x = parent[static_cast<std::size_t>(x)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(x)])];
    return x;
  };
  for (const auto& p : pairs)
    for (const auto& [a, b] : p.matches) {
      const int x = find(offset[static_cast<std::size_t>(p.i)] + a), y = find(offset[static_cast<std::size_t>(p.j)] + b);
      if (x != y) parent[static_cast<std::size_t>(std::max(x, y))] = std::min(x, y);
    }
  std::map<int, Track> groups;
  for (std::size_t img = 0; img < counts.size(); ++img)
    for (int f = 0; f < counts[img]; ++f) {
      const int node = offset[img] + f;
      groups[find(node)].emplace_back(static_cast<int>(img), f);
    }
  std::vector<Track> out;
  for (auto& [root, t] : groups) {
    if (static_cast<int>(t.size()) < min_length) continue;
    bool consistent = true;
    for (std::size_t k = 1; k < t.size() && consistent; ++k) consistent = t[k].first != t[k - 1].first;  // sorted by image
    if (consistent) out.push_back(std::move(t));
  }
  return out;
}

}  // namespace pitlab::estimators
