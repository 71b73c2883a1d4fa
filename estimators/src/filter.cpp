#include "pitlab/estimators/filter.hpp"

#include <tbb/parallel_for.h>

#include <cmath>
#include <cstring>
#include <fmt/format.h>

#include "pitlab/core/kdtree.hpp"
#include "pitlab/core/error.hpp"
#include "pitlab/core/text.hpp"

namespace pitlab::estimators {

std::string OutlierOptions::problem() const {
  if (neighbours < 1) return fmt::format("outlier filter: neighbours must be >= 1 (got {})", neighbours);
  if (!(n_sigma > 0) || !std::isfinite(n_sigma)) return fmt::format("outlier filter: n_sigma must be > 0 (got {})", n_sigma);
  return {};
}

OutlierResult statistical_outliers(const PointCloud& cloud, const OutlierOptions& o) {
  if (const std::string p = o.problem(); !p.empty()) throw InputError({}, p);
  const std::size_t n = cloud.size(), k = static_cast<std::size_t>(o.neighbours);
  for (std::size_t i = 0; i < n; ++i)
    if (!cloud.positions[i].allFinite()) throw InputError({}, fmt::format("outlier filter: point {} has a non-finite coordinate", i));
  OutlierResult r;
  if (n <= k) {
    for (std::size_t i = 0; i < n; ++i) r.kept.push_back(i);
    return r;
  }
  const KdTree3 tree(cloud.positions);
  std::vector<double> mean(n);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096), [&](const auto& range) {
    std::vector<std::uint32_t> idx(k + 1);
    std::vector<double> d2(k + 1);
    for (std::size_t i = range.begin(); i != range.end(); ++i) {
      // k + 1: the point itself is its own nearest neighbour.
      const std::size_t found = tree.knn(cloud.positions[i], k + 1, idx.data(), d2.data());
      double s = 0.0;
      std::size_t m = 0;
      for (std::size_t j = 0; j < found; ++j)
        if (idx[j] != i) s += std::sqrt(d2[j]), ++m;
      mean[i] = m ? s / static_cast<double>(m) : 0.0;
    }
  });
  double sum = 0.0, sum2 = 0.0;
  for (double m : mean) sum += m;
  r.mean_m = sum / static_cast<double>(n);
  for (double m : mean) sum2 += (m - r.mean_m) * (m - r.mean_m);
  r.sd_m = std::sqrt(sum2 / static_cast<double>(n - 1));
  r.threshold_m = r.mean_m + o.n_sigma * r.sd_m;
  for (std::size_t i = 0; i < n; ++i)
    if (mean[i] <= r.threshold_m) r.kept.push_back(i);
  r.removed = n - r.kept.size();
  return r;
}

std::vector<std::size_t> inside(const PointCloud& cloud, const Polygon& area) {
  if (area.frame.is_named() && cloud.frame.is_named() && !(area.frame == cloud.frame))
    throw InputError({}, fmt::format("clip: the area is in {}, the cloud in {}", area.frame.to_string(), cloud.frame.to_string()));
  std::vector<std::size_t> kept;
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (area.contains(cloud.positions[i].head<2>())) kept.push_back(i);
  return kept;
}

FieldCondition parse_field_condition(const std::string& text) {
  static const std::pair<const char*, FieldCondition::Op> kOps[] = {{"<=", FieldCondition::Op::LessEqual}, {">=", FieldCondition::Op::GreaterEqual},
                                                                    {"==", FieldCondition::Op::Equal},     {"!=", FieldCondition::Op::NotEqual},
                                                                    {"<", FieldCondition::Op::Less},       {">", FieldCondition::Op::Greater}};
  for (const auto& [symbol, op] : kOps) {
    const auto at = text.find(symbol);
    if (at == std::string::npos) continue;
    auto trim = [](std::string s) {
      const auto a = s.find_first_not_of(" \t"), b = s.find_last_not_of(" \t");
      return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
    };
    FieldCondition c;
    c.field = trim(text.substr(0, at));
    c.op = op;
    const std::string number = trim(text.substr(at + std::strlen(symbol)));
    const auto v = parse_double(number);
    if (c.field.empty() || !v || !std::isfinite(*v))
      throw InputError({}, fmt::format("'{}' is not FIELD OP NUMBER (e.g. track_length>=3, z>-50)", text));
    c.value = *v;
    return c;
  }
  throw InputError({}, fmt::format("'{}' has no comparison (< <= > >= == !=)", text));
}

std::vector<std::size_t> satisfying(const PointCloud& cloud, const std::vector<FieldCondition>& conditions) {
  std::vector<const ScalarField*> fields;
  std::vector<int> axis;
  for (const FieldCondition& c : conditions) {
    // 0-2: the coordinates, 3-5: the normal's components (nx ny nz), -1: a named field.
    static const char* kBuiltIn[] = {"x", "y", "z", "nx", "ny", "nz"};
    int k = -1;
    for (int b = 0; b < 6; ++b)
      if (c.field == kBuiltIn[b] && (b < 3 || cloud.has_normals())) k = b;
    axis.push_back(k);
    fields.push_back(k >= 0 ? nullptr : cloud.field(c.field));
    if (k < 0 && !fields.back()) {
      std::string have = cloud.has_normals() ? "x, y, z, nx, ny, nz" : "x, y, z";
      for (const auto& f : cloud.fields) have += ", " + f.name;
      throw InputError({}, fmt::format("the cloud has no field '{}' (it has {})", c.field, have));
    }
  }
  std::vector<std::size_t> kept;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    bool ok = true;
    for (std::size_t k = 0; ok && k < conditions.size(); ++k) {
      const int a = axis[k];
      const double v = a < 0 ? fields[k]->values[i] : a < 3 ? cloud.positions[i](a) : double(cloud.normals[i](a - 3)),
                   t = conditions[k].value;
      switch (conditions[k].op) {
        case FieldCondition::Op::Less: ok = v < t; break;
        case FieldCondition::Op::LessEqual: ok = v <= t; break;
        case FieldCondition::Op::Greater: ok = v > t; break;
        case FieldCondition::Op::GreaterEqual: ok = v >= t; break;
        case FieldCondition::Op::Equal: ok = v == t; break;
        case FieldCondition::Op::NotEqual: ok = v != t; break;
      }
    }
    if (ok) kept.push_back(i);
  }
  return kept;
}

}  // namespace pitlab::estimators
