#include "patchmatch.hpp"

#include <tbb/parallel_for.h>

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace pitlab::estimators::detail {
namespace {

constexpr int kMaxSources = 8;
constexpr int kMaxSamples = 81;  // (2 r / step + 1)^2 for r / step <= 4

// SplitMix64 (Steele et al. 2014): a counter-based generator, so that each pixel's random draws
// depend on (seed, iteration, pixel) only and the result is the same on any number of threads.
std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}
struct Random {
  std::uint64_t state;
  double uniform() { return static_cast<double>((state = mix(state)) >> 11) * 0x1.0p-53; }
  double normal() {
    const double a = std::max(uniform(), 1e-300), b = uniform();
    return std::sqrt(-2.0 * std::log(a)) * std::cos(2.0 * 3.14159265358979323846 * b);
  }
};

float bilinear(const cv::Mat& m, float x, float y) {
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const float fx = x - static_cast<float>(x0), fy = y - static_cast<float>(y0);
  const float* r0 = m.ptr<float>(y0) + x0;
  const float* r1 = m.ptr<float>(y0 + 1) + x0;
  return (1 - fy) * ((1 - fx) * r0[0] + fx * r0[1]) + fy * ((1 - fx) * r1[0] + fx * r1[1]);
}

struct Hypothesis {
  float z = 0;
  Eigen::Vector3f n = Eigen::Vector3f(0, 0, -1);
};

class Matcher {
 public:
  Matcher(const cv::Mat& ref, const std::vector<PmSource>& sources, double f, double cx, double cy, const PmOptions& o)
      : ref_(ref), o_(o), f_(static_cast<float>(f)), cx_(static_cast<float>(cx)), cy_(static_cast<float>(cy)) {
    K_ << f_, 0, cx_, 0, f_, cy_, 0, 0, 1;
    Kinv_ = K_.inverse();
    for (std::size_t k = 0; k < sources.size() && k < kMaxSources; ++k) {
      const PmSource& s = sources[k];
      src_.push_back(&s.gray);
      R_.push_back(s.R.cast<float>());
      t_.push_back(s.t.cast<float>());
    }
  }

  // The reference window at (u, v): each sample's weight (1, or the bilateral weight of its grey
  // level's difference from the centre's and its distance, Schoenberger et al. 2016 eq. 2 after
  // Yoon & Kweon 2006) and its weighted deviation from the window's weighted mean; false where
  // the window is too flat to match.
  bool window(int u, int v, float* weight, float* centred, float* var_a) const {
    const int r = o_.window_radius, s = o_.window_step;
    const float centre = ref_.at<float>(v, u);
    const float inv_c = o_.bilateral_sigma > 0 ? static_cast<float>(0.5 / (o_.bilateral_sigma * o_.bilateral_sigma)) : 0.f;
    const float inv_s = o_.bilateral_sigma > 0 ? 0.5f / static_cast<float>(r * r) : 0.f;
    float sum = 0, wsum = 0;
    int k = 0;
    for (int dv = -r; dv <= r; dv += s)
      for (int du = -r; du <= r; du += s, ++k) {
        const float a = ref_.at<float>(v + dv, u + du);
        const float w = inv_c > 0 ? std::exp(-(a - centre) * (a - centre) * inv_c - static_cast<float>(du * du + dv * dv) * inv_s) : 1.f;
        weight[k] = w, centred[k] = a, sum += w * a, wsum += w;
      }
    const float mean = sum / wsum;
    float ss = 0;
    for (int i = 0; i < k; ++i) {
      const float d = centred[i] - mean;
      ss += weight[i] * d * d;
      centred[i] = weight[i] * d;
    }
    *var_a = ss;
    return ss / wsum >= static_cast<float>(o_.min_texture_sd * o_.min_texture_sd) && ss > 0;
  }

  // Aggregated 1 - NCC of the plane through depth z along pixel (u, v)'s ray with normal n
  // (reference camera frame): the mean over the best half of the sources; 2 where it cannot be had.
  float cost(int u, int v, const Hypothesis& h, const float* weight, const float* centred, float var_a) const {
    const Eigen::Vector3f ray((static_cast<float>(u) - cx_) / f_, (static_cast<float>(v) - cy_) / f_, 1.f);
    const float nr = h.n.dot(ray);
    if (!(nr < -1e-3f) || !(h.z > 0)) return 2.f;
    const float d = h.z * nr;  // n . X on the plane
    const int r = o_.window_radius, step = o_.window_step;
    const int w = ref_.cols, hgt = ref_.rows;
    std::array<float, kMaxSources> costs{};
    const std::size_t m = src_.size();
    for (std::size_t s = 0; s < m; ++s) {
      // X_s = (R + t n^T / d) X for X on the plane n . X = d (reference frame).
      const Eigen::Matrix3f H = K_ * (R_[s] + t_[s] * (h.n.transpose() / d)) * Kinv_;
      const Eigen::Vector3f c0 = H.col(0), c1 = H.col(1);
      const Eigen::Vector3f h0 = H * Eigen::Vector3f(static_cast<float>(u), static_cast<float>(v), 1.f);
      const cv::Mat& img = *src_[s];
      float sb = 0, sbb = 0, sab = 0, wsum = 0;
      int k = 0;
      bool inside = true;
      for (int dv = -r; dv <= r && inside; dv += step) {
        const Eigen::Vector3f row = h0 + static_cast<float>(dv) * c1;
        for (int du = -r; du <= r; du += step, ++k) {
          const Eigen::Vector3f q = row + static_cast<float>(du) * c0;
          if (!(q.z() > 0)) {
            inside = false;
            break;
          }
          const float x = q.x() / q.z(), y = q.y() / q.z();
          if (!(x >= 0 && y >= 0 && x < static_cast<float>(w - 1) && y < static_cast<float>(hgt - 1))) {
            inside = false;
            break;
          }
          const float b = bilinear(img, x, y);
          const float wb = weight[k] * b;
          sb += wb, sbb += wb * b, sab += centred[k] * b, wsum += weight[k];
        }
      }
      float c = 2.f;
      if (inside) {
        const float var_b = sbb - sb * sb / wsum;
        if (var_b > 1e-6f) c = 1.f - sab / std::sqrt(var_a * var_b);
      }
      costs[s] = c;
    }
    std::sort(costs.begin(), costs.begin() + static_cast<std::ptrdiff_t>(m));
    const std::size_t best = std::max<std::size_t>(1, (m + 1) / 2);
    float sum = 0;
    for (std::size_t i = 0; i < best; ++i) sum += costs[i];
    return sum / static_cast<float>(best);
  }

  Eigen::Vector3f ray(int u, int v) const { return {(static_cast<float>(u) - cx_) / f_, (static_cast<float>(v) - cy_) / f_, 1.f}; }

 private:
  const cv::Mat& ref_;
  const PmOptions& o_;
  float f_, cx_, cy_;
  Eigen::Matrix3f K_, Kinv_;
  std::vector<const cv::Mat*> src_;
  std::vector<Eigen::Matrix3f> R_;
  std::vector<Eigen::Vector3f> t_;
};

// A unit normal within about `sigma` radians of n, turned towards the camera along `ray`.
Eigen::Vector3f perturbed(const Eigen::Vector3f& n, double sigma, Random& rng, const Eigen::Vector3f& ray) {
  Eigen::Vector3f p = n + Eigen::Vector3f(static_cast<float>(sigma * rng.normal()), static_cast<float>(sigma * rng.normal()),
                                          static_cast<float>(sigma * rng.normal()));
  p.normalize();
  if (p.dot(ray) > 0) p = -p;
  return p;
}

}  // namespace

PmResult patchmatch(const cv::Mat& ref, const std::vector<PmSource>& sources, double f, double cx, double cy, const PmOptions& o) {
  const int r = o.window_radius, st = std::max(1, o.stride);
  const int w = ref.cols / st, h = ref.rows / st;  // the map's grid
  PmResult out;
  out.depth = cv::Mat(h, w, CV_32F, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  out.normal = cv::Mat(h, w, CV_32FC3, cv::Scalar(0, 0, 0));
  out.cost = cv::Mat(h, w, CV_32F, cv::Scalar(2.f));
  // Map pixels whose window lies inside the image: i in [lo, hi_u), j in [lo, hi_v).
  const int lo = (r + st - 1) / st, hi_u = std::min(w, (ref.cols - 1 - r) / st + 1), hi_v = std::min(h, (ref.rows - 1 - r) / st + 1);
  if (sources.empty() || hi_u <= lo || hi_v <= lo) return out;
  const Matcher matcher(ref, sources, f, cx, cy, o);
  std::vector<Hypothesis> hyp(static_cast<std::size_t>(w) * h);
  std::vector<float> cost(hyp.size(), 2.f);
  std::vector<char> textured(hyp.size(), 0);
  auto at = [w](int i, int j) { return static_cast<std::size_t>(j) * w + i; };
  const double inv_lo = 1.0 / o.max_depth, inv_hi = 1.0 / o.min_depth;

  // Random start: inverse depth uniform over the range, the normal within about 35 degrees of
  // facing the camera (Galliani et al.: random planes, most of them wrong; propagation spreads the good ones).
  tbb::parallel_for(lo, hi_v, [&](int j) {
    float weight[kMaxSamples], centred[kMaxSamples], var_a = 0;
    for (int i = lo; i < hi_u; ++i) {
      const int u = i * st, v = j * st;
      Random rng{o.seed ^ mix(static_cast<std::uint64_t>(at(i, j)))};
      const std::size_t k = at(i, j);
      if (!(textured[k] = matcher.window(u, v, weight, centred, &var_a))) continue;
      const Eigen::Vector3f ray = matcher.ray(u, v);
      hyp[k].z = static_cast<float>(1.0 / (inv_lo + rng.uniform() * (inv_hi - inv_lo)));
      hyp[k].n = perturbed(-ray.normalized(), 0.6, rng, ray);
      cost[k] = matcher.cost(u, v, hyp[k], weight, centred, var_a);
    }
  });

  // Red-black sweeps on the map's grid: pixels of one colour take the best of their neighbours'
  // planes (the four adjacent and four at 5 map pixels, all of the other colour) and then random
  // refinements.
  static const int kNb[8][2] = {{-1, 0}, {1, 0}, {0, -1}, {0, 1}, {-5, 0}, {5, 0}, {0, -5}, {0, 5}};
  for (int it = 0; it < o.iterations; ++it)
    for (int colour = 0; colour < 2; ++colour)
      tbb::parallel_for(lo, hi_v, [&](int j) {
        float weight[kMaxSamples], centred[kMaxSamples], var_a = 0;
        for (int i = lo + ((j + colour + lo) & 1); i < hi_u; i += 2) {
          const std::size_t k = at(i, j);
          if (!textured[k]) continue;
          const int u = i * st, v = j * st;
          matcher.window(u, v, weight, centred, &var_a);
          const Eigen::Vector3f ray = matcher.ray(u, v);
          Hypothesis best = hyp[k];
          float best_cost = cost[k];
          auto consider = [&](const Hypothesis& c) {
            if (!(c.z >= o.min_depth && c.z <= o.max_depth)) return;
            const float q = matcher.cost(u, v, c, weight, centred, var_a);
            if (q < best_cost) best_cost = q, best = c;
          };
          for (const auto& d : kNb) {
            const int in = i + d[0], jn = j + d[1];
            if (in < lo || jn < lo || in >= hi_u || jn >= hi_v || !textured[at(in, jn)]) continue;
            const Hypothesis& nb = hyp[at(in, jn)];
            // The neighbour's plane, where it crosses this pixel's ray.
            const float denom = nb.n.dot(ray);
            if (!(denom < -1e-3f)) continue;
            const Hypothesis c{nb.z * nb.n.dot(matcher.ray(in * st, jn * st)) / denom, nb.n};
            // Converged regions share one plane: a candidate that is the pixel's own is not costed again.
            if (std::abs(c.z - best.z) < 1e-4f * best.z && c.n.dot(best.n) > 0.99999f) continue;
            consider(c);
          }
          Random rng{o.seed ^ mix(static_cast<std::uint64_t>(k) * 131 + static_cast<std::uint64_t>(it) * 2 + static_cast<std::uint64_t>(colour) + 1)};
          const double scale = std::pow(0.5, it + 1);
          const double inv = 1.0 / best.z + (rng.uniform() * 2 - 1) * 0.5 * scale * (inv_hi - inv_lo);
          const Hypothesis base = best;
          if (inv > 0) consider({static_cast<float>(1.0 / inv), base.n});
          consider({base.z, perturbed(base.n, scale, rng, ray)});
          const double inv2 = 1.0 / base.z + (rng.uniform() * 2 - 1) * 0.1 * scale * (inv_hi - inv_lo);
          if (inv2 > 0) consider({static_cast<float>(1.0 / inv2), perturbed(base.n, 0.5 * scale, rng, ray)});
          hyp[k] = best, cost[k] = best_cost;
        }
      });

  for (int j = lo; j < hi_v; ++j)
    for (int i = lo; i < hi_u; ++i) {
      const std::size_t k = at(i, j);
      out.cost.at<float>(j, i) = cost[k];
      if (!textured[k] || !(cost[k] <= o.max_cost)) continue;
      out.depth.at<float>(j, i) = hyp[k].z;
      out.normal.at<cv::Vec3f>(j, i) = cv::Vec3f(hyp[k].n.x(), hyp[k].n.y(), hyp[k].n.z());
    }
  return out;
}

}  // namespace pitlab::estimators::detail
