#include "pitlab/validation/accuracy.hpp"

#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/students_t.hpp>

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <stdexcept>

namespace pitlab::validation {
namespace {

AxisStats axis(const std::vector<double>& e) {
  const double n = static_cast<double>(e.size());
  AxisStats s;
  s.min = *std::min_element(e.begin(), e.end());
  s.max = *std::max_element(e.begin(), e.end());
  double sum2 = 0.0;
  for (double v : e) s.mean += v / n, sum2 += v * v;
  s.rmse = std::sqrt(sum2 / n);
  double m2 = 0.0, m3 = 0.0, m4 = 0.0;
  for (double v : e) {
    const double d = v - s.mean;
    m2 += d * d / n, m3 += d * d * d / n, m4 += d * d * d * d / n;
  }
  s.sd = e.size() > 1 ? std::sqrt(m2 * n / (n - 1)) : 0.0;
  if (e.size() > 1 && s.sd > 0) {
    s.bias_t = s.mean / (s.sd / std::sqrt(n));
    const boost::math::students_t t(n - 1);
    s.bias_p = 2 * boost::math::cdf(boost::math::complement(t, std::abs(s.bias_t)));
  }
  if (e.size() > 2 && m2 > 0) {
    const double skew = m3 / std::pow(m2, 1.5), kurt = m4 / (m2 * m2);
    s.jarque_bera = n / 6 * (skew * skew + (kurt - 3) * (kurt - 3) / 4);
    s.normal_p = boost::math::cdf(boost::math::complement(boost::math::chi_squared(2), s.jarque_bera));
  }
  return s;
}

}  // namespace

AccuracyReport accuracy_of(const std::vector<Eigen::Vector3d>& errors, const AccuracyOptions& o) {
  if (errors.empty()) throw std::invalid_argument("no points to assess");
  for (const auto& e : errors)
    if (!e.allFinite()) throw std::invalid_argument("a point error is not finite");
  AccuracyReport r;
  r.n = static_cast<int>(errors.size());
  std::vector<double> ex, ey, ez;
  for (const auto& e : errors) ex.push_back(e.x()), ey.push_back(e.y()), ez.push_back(e.z());
  r.x = axis(ex), r.y = axis(ey), r.z = axis(ez);
  r.rmse_h = std::hypot(r.x.rmse, r.y.rmse);
  r.rmse_3d = std::sqrt(r.x.rmse * r.x.rmse + r.y.rmse * r.y.rmse + r.z.rmse * r.z.rmse);
  const double lo = std::min(r.x.rmse, r.y.rmse), hi = std::max(r.x.rmse, r.y.rmse);
  r.nssda_h_circular = hi == 0 || lo / hi >= 0.6;
  r.nssda_h95 = r.nssda_h_circular ? 1.7308 * r.rmse_h : 2.4477 * 0.5 * (r.x.rmse + r.y.rmse);
  r.nssda_v95 = 1.9600 * r.z.rmse;
  r.asprs_rmse_h = std::hypot(r.rmse_h, o.survey_rmse_h_m);
  r.asprs_rmse_v = std::hypot(r.z.rmse, o.survey_rmse_v_m);
  if (o.gsd_m) r.rmse_h_per_gsd = r.rmse_h / *o.gsd_m, r.rmse_v_per_gsd = r.z.rmse / *o.gsd_m;
  // The class is the RMSE rounded up to the next whole centimetre (ASPRS Ed. 2 names classes by
  // their RMSE in cm).
  const double class_h = std::ceil(r.asprs_rmse_h * 100 - 1e-9), class_v = std::ceil(r.asprs_rmse_v * 100 - 1e-9);
  r.asprs_statement = fmt::format(
      "This data set was tested to meet ASPRS Positional Accuracy Standards for Digital Geospatial Data, Edition 2 (2023) "
      "for a {:.0f} cm RMSE_H horizontal positional accuracy class and a {:.0f} cm RMSE_V vertical accuracy class. "
      "The tested accuracy was RMSE_H = {:.1f} cm and RMSE_V = {:.1f} cm, check-point survey error included ({:.1f} cm "
      "horizontal, {:.1f} cm vertical), from {} check points{}.",
      std::max(1.0, class_h), std::max(1.0, class_v), 100 * r.asprs_rmse_h, 100 * r.asprs_rmse_v, 100 * o.survey_rmse_h_m,
      100 * o.survey_rmse_v_m, r.n, r.n < 30 ? ", fewer than the 30 the standard requires" : "");
  return r;
}

DemErrorStats dem_error_stats(std::vector<double> dz) {
  if (dz.empty()) throw std::invalid_argument("dem_error_stats: no height errors");
  DemErrorStats r;
  r.n = dz.size();
  double sum = 0.0, sum2 = 0.0;
  r.min = r.max = dz.front();
  for (double e : dz) {
    if (!std::isfinite(e)) throw std::invalid_argument("dem_error_stats: non-finite height error");
    sum += e, sum2 += e * e;
    r.min = std::min(r.min, e), r.max = std::max(r.max, e);
  }
  const double n = static_cast<double>(r.n);
  r.mean = sum / n;
  r.rmse = std::sqrt(sum2 / n);
  double ss = 0.0;
  for (double e : dz) ss += (e - r.mean) * (e - r.mean);
  r.sd = r.n > 1 ? std::sqrt(ss / (n - 1)) : 0.0;
  // Rank ceil(p n) counted from 1: the smallest value with at least p of the sample at or below it.
  auto quantile = [](std::vector<double>& v, double p) {
    const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(std::max(1.0, std::ceil(p * static_cast<double>(v.size())))) - 1);
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
    return v[k];
  };
  r.median = quantile(dz, 0.5);
  std::vector<double> dev(dz.size()), mag(dz.size());
  for (std::size_t i = 0; i < dz.size(); ++i) dev[i] = std::abs(dz[i] - r.median), mag[i] = std::abs(dz[i]);
  r.nmad = 1.4826 * quantile(dev, 0.5);
  r.abs_q683 = quantile(mag, 0.683);
  r.abs_q95 = quantile(mag, 0.95);
  return r;
}

}  // namespace pitlab::validation
