#include "pitlab/estimators/volume.hpp"

#include <algorithm>
#include <deque>
#include <cmath>
#include <cstdint>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "pitlab/core/error.hpp"

namespace pitlab::estimators {

namespace {

bool near_integer(double v) { return std::abs(v - std::round(v)) < 1e-6; }

// Sutherland-Hodgman: the part of `ring` inside the axis-aligned box (a convex clip window, so the
// result's area is exact even for a concave ring; degenerate connecting edges have no area).
Ring clip_to_box(const Ring& ring, double x0, double x1, double y0, double y1) {
  Ring out = ring;
  auto clip = [&out](auto inside, auto cross) {
    if (out.empty()) return;
    Ring in;
    in.swap(out);
    for (std::size_t i = 0; i < in.size(); ++i) {
      const Eigen::Vector2d& a = in[i];
      const Eigen::Vector2d& b = in[(i + 1) % in.size()];
      const bool ia = inside(a), ib = inside(b);
      if (ia) out.push_back(a);
      if (ia != ib) out.push_back(cross(a, b));
    }
  };
  auto at_x = [](double x) {
    return [x](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
      return Eigen::Vector2d(x, a.y() + (b.y() - a.y()) * (x - a.x()) / (b.x() - a.x()));
    };
  };
  auto at_y = [](double y) {
    return [y](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
      return Eigen::Vector2d(a.x() + (b.x() - a.x()) * (y - a.y()) / (b.y() - a.y()), y);
    };
  };
  clip([x0](const Eigen::Vector2d& p) { return p.x() >= x0; }, at_x(x0));
  clip([x1](const Eigen::Vector2d& p) { return p.x() <= x1; }, at_x(x1));
  clip([y0](const Eigen::Vector2d& p) { return p.y() >= y0; }, at_y(y0));
  clip([y1](const Eigen::Vector2d& p) { return p.y() <= y1; }, at_y(y1));
  return out;
}

double area_in_box(const Polygon& poly, double x0, double x1, double y0, double y1) {
  double a = std::abs(signed_area(clip_to_box(poly.outer, x0, x1, y0, y1)));
  for (const Ring& h : poly.holes) a -= std::abs(signed_area(clip_to_box(h, x0, x1, y0, y1)));
  return std::max(a, 0.0);
}

VolumeUncertainty combine(double random_var, double area, double cell_area, double gap_var, const std::vector<double>& counted, const Raster& dod,
                          const VolumeOptions& o) {
  VolumeUncertainty u;
  u.gap_m3 = std::sqrt(gap_var);
  if (o.dod_error && o.bias_reference) {
    const MeanDifferenceVariance d = difference_of_means_variance(*o.dod_error, dod, counted, o.bias_reference->values);
    u.random_m3 = area * std::sqrt(d.nugget_m2);
    u.correlated_m3 = area * std::sqrt(d.correlated_m2);
  } else if (o.dod_error) {
    // mean_error_variance over N = area / A_c cells: nugget / N + sum_k s_k f; times area^2.
    u.random_m3 = std::sqrt(area * cell_area * o.dod_error->nugget_m2);
    double correlated = 0;
    for (const auto& k : o.dod_error->components) correlated += k.sill_m2 * disc_variance_factor(area, k.range_m);
    u.correlated_m3 = area * std::sqrt(correlated);
  } else {
    u.random_m3 = std::sqrt(random_var);
    u.correlated_m3 = area * o.correlated_sigma_m * std::sqrt(disc_variance_factor(area, o.correlation_range_m));
  }
  u.systematic_m3 = area * o.systematic_sigma_m;
  u.total_m3 = std::sqrt(u.random_m3 * u.random_m3 + u.correlated_m3 * u.correlated_m3 + u.systematic_m3 * u.systematic_m3 + gap_var);
  return u;
}

// The gap term's variance: per hole of `sigma` (4-connected cells with sigma > 0 and area > 0),
// the sum of area x sigma (one unknown per hole), squared; holes add. `area` holds each cell's
// area counted by the volume (0 for cells it leaves out).
double gap_variance(const Raster& sigma, const std::vector<double>& area) {
  cv::Mat in(sigma.height, sigma.width, CV_8U, cv::Scalar(0));
  for (std::size_t i = 0; i < area.size(); ++i)
    if (sigma.values[i] > 0 && area[i] > 0) in.data[i] = 1;
  cv::Mat labels;
  const int n = cv::connectedComponents(in, labels, 4, CV_32S);
  std::vector<double> hole(static_cast<std::size_t>(n), 0.0);  // label 0: outside every hole
  const auto* label = labels.ptr<std::int32_t>(0);
  for (std::size_t i = 0; i < area.size(); ++i)
    if (label[i] > 0) hole[static_cast<std::size_t>(label[i])] += area[i] * sigma.values[i];
  double v = 0.0;
  for (double x : hole) v += x * x;
  return v;
}

void check_same_grid(const Raster& a, const Raster& b, const char* what) {
  if (a.width != b.width || a.height != b.height || std::abs(a.transform.origin_x - b.transform.origin_x) > 1e-9 ||
      std::abs(a.transform.origin_y - b.transform.origin_y) > 1e-9 || a.transform.cell_width != b.transform.cell_width)
    throw InputError({}, fmt::format("the {} raster is not on the DoD's grid", what));
}

}  // namespace

Raster dem_difference(const Raster& after, const Raster& before) {
  if (!(after.frame == before.frame))
    throw InputError({}, fmt::format("the DEMs are in different frames ({} after, {} before); convert one first", after.frame.to_string(),
                                     before.frame.to_string()));
  const GeoTransform &ta = after.transform, &tb = before.transform;
  const double rel = std::abs(ta.cell_width - tb.cell_width) + std::abs(ta.cell_height - tb.cell_height);
  const double dc = (tb.origin_x - ta.origin_x) / ta.cell_width, dr = (tb.origin_y - ta.origin_y) / ta.cell_height;
  if (rel > 1e-9 * std::abs(ta.cell_width) || !near_integer(dc) || !near_integer(dr))
    throw InputError({}, fmt::format("the DEMs' grids do not share cells (cells {} x {} m and {} x {} m, origins ({}, {}) and ({}, {})); "
                                     "grid both at one resolution, or onto one grid",
                                     ta.cell_width, -ta.cell_height, tb.cell_width, -tb.cell_height, ta.origin_x, ta.origin_y, tb.origin_x,
                                     tb.origin_y));
  // before's cell (c, r) is after's (c + dc, r + dr).
  const int oc = static_cast<int>(std::lround(dc)), orow = static_cast<int>(std::lround(dr));
  const int c0 = std::max(0, oc), r0 = std::max(0, orow);
  const int c1 = std::min(after.width, oc + before.width), r1 = std::min(after.height, orow + before.height);
  if (c1 <= c0 || r1 <= r0) throw InputError({}, "the DEMs do not overlap");
  GeoTransform t = ta;
  t.origin_x += c0 * ta.cell_width;
  t.origin_y += r0 * ta.cell_height;
  Raster d = Raster::filled(c1 - c0, r1 - r0, t, after.frame);
  for (int r = r0; r < r1; ++r)
    for (int c = c0; c < c1; ++c) d.at(c - c0, r - r0) = after.at(c, r) - before.at(c - oc, r - orow);
  return d;
}

Raster minus_plane(const Raster& dem, double plane_z) {
  Raster d = dem;
  for (double& v : d.values) v -= plane_z;
  return d;
}

Raster eroded(const Raster& cells, double distance_m) {
  if (!(distance_m >= 0)) throw InputError({}, fmt::format("erosion: distance must be >= 0 m (got {})", distance_m));
  Raster out = Raster::filled(cells.width, cells.height, cells.transform, cells.frame, 0.0);
  if (cells.width == 0 || cells.height == 0) return out;
  // Padded by one cell of "inside" so that the grid's edge is not read as a boundary.
  cv::Mat in(cells.height + 2, cells.width + 2, CV_8U, cv::Scalar(255));
  for (int r = 0; r < cells.height; ++r)
    for (int c = 0; c < cells.width; ++c) in.at<std::uint8_t>(r + 1, c + 1) = cells.at(c, r) > 0 ? 255 : 0;
  cv::Mat dist;
  cv::distanceTransform(in, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  const double cell = std::sqrt(cells.transform.cell_area());
  for (int r = 0; r < cells.height; ++r)
    for (int c = 0; c < cells.width; ++c)
      if (cells.at(c, r) > 0 && dist.at<float>(r + 1, c + 1) * cell > distance_m) out.at(c, r) = 1.0;
  return out;
}

Raster mask_fractions(const Raster& grid, const Polygon& mask) {
  if (const std::string p = mask.problem(); !p.empty()) throw InputError({}, "mask polygon: " + p);
  if (!(mask.frame == grid.frame) && mask.frame.is_named())
    throw InputError({}, fmt::format("the mask is in {} but the raster in {}", mask.frame.to_string(), grid.frame.to_string()));
  Raster f = Raster::filled(grid.width, grid.height, grid.transform, grid.frame, 0.0);
  const GeoTransform& t = grid.transform;
  const Bounds2 b = bounds_of(mask.outer);
  // Corner (c, r) is at origin + (c cw, r ch). Corners of the cells the mask's bounds touch:
  const Eigen::Vector2d lo = t.col_row({b.min.x(), b.max.y()}), hi = t.col_row({b.max.x(), b.min.y()});
  const int c0 = std::clamp(static_cast<int>(std::floor(std::min(lo.x(), hi.x()))), 0, grid.width);
  const int c1 = std::clamp(static_cast<int>(std::ceil(std::max(lo.x(), hi.x()))), 0, grid.width);
  const int r0 = std::clamp(static_cast<int>(std::floor(std::min(lo.y(), hi.y()))), 0, grid.height);
  const int r1 = std::clamp(static_cast<int>(std::ceil(std::max(lo.y(), hi.y()))), 0, grid.height);
  if (c1 <= c0 || r1 <= r0) return f;
  const int nc = c1 - c0 + 1;
  std::vector<char> inside(static_cast<std::size_t>(nc) * (r1 - r0 + 1));
  for (int r = r0; r <= r1; ++r)
    for (int c = c0; c <= c1; ++c)
      inside[static_cast<std::size_t>(r - r0) * nc + (c - c0)] =
          mask.contains({t.origin_x + c * t.cell_width, t.origin_y + r * t.cell_height});
  const double cell_area = t.cell_area();
  auto clipped = [&](int c, int r) {
    const double xa = t.origin_x + c * t.cell_width, xb = xa + t.cell_width;
    const double ya = t.origin_y + (r + 1) * t.cell_height, yb = t.origin_y + r * t.cell_height;
    return area_in_box(mask, std::min(xa, xb), std::max(xa, xb), std::min(ya, yb), std::max(ya, yb)) / cell_area;
  };
  for (int r = r0; r < r1; ++r) {
    for (int c = c0; c < c1; ++c) {
      const std::size_t k = static_cast<std::size_t>(r - r0) * nc + (c - c0);
      const int n = inside[k] + inside[k + 1] + inside[k + nc] + inside[k + nc + 1];
      f.at(c, r) = n == 4 ? 1.0 : n == 0 ? 0.0 : clipped(c, r);
    }
  }
  // A cell holding a vertex may have all four corners on one side: clip those too.
  auto vertex_cells = [&](const Ring& ring) {
    for (const auto& v : ring) {
      const Eigen::Vector2d cr = t.col_row(v);
      const int c = static_cast<int>(std::floor(cr.x())), r = static_cast<int>(std::floor(cr.y()));
      if (c >= 0 && r >= 0 && c < grid.width && r < grid.height) f.at(c, r) = clipped(c, r);
    }
  };
  vertex_cells(mask.outer);
  for (const Ring& h : mask.holes) vertex_cells(h);
  return f;
}

std::string VolumeOptions::problem() const {
  if (!(sigma_before_m >= 0) || !(sigma_after_m >= 0)) return "the DEM sigmas must be >= 0";
  if (!(lod_t >= 0)) return fmt::format("lod_t must be >= 0, not {}", lod_t);
  if (!(correlated_sigma_m >= 0) || !(correlation_range_m >= 0)) return "the correlated error's sigma and range must be >= 0";
  if (correlated_sigma_m > 0 && !(correlation_range_m > 0)) return "a correlated error needs its correlation range (> 0 m)";
  if (!(systematic_sigma_m >= 0)) return "the systematic sigma must be >= 0";
  if (dod_error && (!(dod_error->nugget_m2 >= 0) || std::any_of(dod_error->components.begin(), dod_error->components.end(), [](const SphericalComponent& k) {
                      return !(k.sill_m2 >= 0) || !(k.range_m > 0);
                    })))
    return "the stable-ground error model needs sills >= 0 and ranges > 0";
  if (!(min_coverage >= 0 && min_coverage <= 1)) return fmt::format("min_coverage must be in [0, 1], not {}", min_coverage);
  return "";
}

Raster bridged_sigma(const Raster& dem, const Raster& counts) {
  check_same_grid(dem, counts, "counts");
  const int w = dem.width, h = dem.height;
  Raster out = dem;
  auto measured = [&](std::size_t i) { return std::isfinite(dem.values[i]) && counts.values[i] > 0; };
  // Cells (8-neighbour steps) from each cell with a value to the nearest measured one: a
  // breadth-first search from all measured cells at once.
  std::vector<int> dist(dem.values.size(), -1);
  std::deque<std::size_t> queue;
  double points = 0.0, valid = 0.0;
  for (std::size_t i = 0; i < dem.values.size(); ++i) {
    if (std::isfinite(out.values[i])) out.values[i] = 0.0, valid += 1;
    if (measured(i)) dist[i] = 0, queue.push_back(i), points += counts.values[i];
  }
  while (!queue.empty()) {
    const std::size_t i = queue.front();
    queue.pop_front();
    const int c = static_cast<int>(i % static_cast<std::size_t>(w)), r = static_cast<int>(i / static_cast<std::size_t>(w));
    for (int dr = -1; dr <= 1; ++dr)
      for (int dc = -1; dc <= 1; ++dc) {
        const int cc = c + dc, rr = r + dr;
        if (cc < 0 || rr < 0 || cc >= w || rr >= h) continue;
        const std::size_t j = static_cast<std::size_t>(rr) * w + cc;
        if (dist[j] < 0 && std::isfinite(dem.values[j])) dist[j] = dist[i] + 1, queue.push_back(j);
      }
  }
  // Points sparser than the cells leave gaps of about their spacing everywhere (1 / sqrt(points
  // per cell) cells): the interpolation across those is gridding, not a hole. A cell is inside
  // a hole when it lies more than twice that spacing (and more than one cell) from a measured cell.
  const double per_cell = valid > 0 ? points / valid : 0.0;
  const int reach = std::max(1, static_cast<int>(std::lround(2.0 / std::sqrt(std::max(per_cell, 1e-12)))));
  for (std::size_t i = 0; i < dem.values.size(); ++i) {
    if (!std::isfinite(dem.values[i])) continue;
    if (dist[i] < 0) {
      out.values[i] = std::numeric_limits<double>::quiet_NaN();  // no measured cell anywhere: no bound
      continue;
    }
    if (dist[i] <= reach) continue;
    // The heights that bound it: the measured cells within one step beyond its distance.
    const int c = static_cast<int>(i % static_cast<std::size_t>(w)), r = static_cast<int>(i / static_cast<std::size_t>(w)), R = dist[i] + 1;
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (int rr = std::max(0, r - R); rr <= std::min(h - 1, r + R); ++rr)
      for (int cc = std::max(0, c - R); cc <= std::min(w - 1, c + R); ++cc) {
        const std::size_t j = static_cast<std::size_t>(rr) * w + cc;
        if (measured(j)) lo = std::min(lo, dem.values[j]), hi = std::max(hi, dem.values[j]);
      }
    out.values[i] = (hi - lo) / std::sqrt(12.0);
  }
  return out;
}

VolumeResult volume(const Raster& dod, const VolumeOptions& o) {
  if (const std::string p = o.problem(); !p.empty()) throw InputError({}, "volume options: " + p);
  if (o.sigma_before) check_same_grid(dod, *o.sigma_before, "before-sigma");
  if (o.sigma_after) check_same_grid(dod, *o.sigma_after, "after-sigma");
  if (o.bridged_before) check_same_grid(dod, *o.bridged_before, "before-bridged");
  if (o.bridged_after) check_same_grid(dod, *o.bridged_after, "after-bridged");
  if (o.bias_reference) check_same_grid(dod, *o.bias_reference, "bias-reference");
  const Raster weights = o.mask ? mask_fractions(dod, *o.mask) : Raster::filled(dod.width, dod.height, dod.transform, dod.frame, 1.0);
  const double ac = dod.transform.cell_area();
  VolumeResult v;
  v.lod_t = o.lod_t;
  double random_var = 0, lod_random_var = 0, lod_sum = 0;
  // Each cell's area as the volume counts it, and as the LoD volume does: the gap term's weights.
  std::vector<double> counted(dod.values.size(), 0.0), lod_counted(dod.values.size(), 0.0);
  for (std::size_t i = 0; i < dod.values.size(); ++i) {
    const double w = weights.values[i];
    if (w <= 0) continue;
    const double a = w * ac;
    v.mask_area_m2 += a;
    const double dz = dod.values[i];
    if (std::isnan(dz)) {
      v.nodata_area_m2 += a;
      continue;
    }
    v.valid_area_m2 += a;
    counted[i] = a;
    if ((o.bridged_before && o.bridged_before->values[i] > 0) || (o.bridged_after && o.bridged_after->values[i] > 0)) v.bridged_area_m2 += a;
    (dz > 0 ? v.fill_m3 : v.cut_m3) += std::abs(dz) * a;
    const double sb = o.sigma_before ? o.sigma_before->values[i] : o.sigma_before_m;
    const double sa = o.sigma_after ? o.sigma_after->values[i] : o.sigma_after_m;
    const double s = std::sqrt(sb * sb + sa * sa);
    random_var += (a * s) * (a * s);
    const double lod = o.lod_t * s;
    lod_sum += lod * a;
    if (lod > 0 && std::abs(dz) > lod) {
      (dz > 0 ? v.lod_fill_m3 : v.lod_cut_m3) += std::abs(dz) * a;
      v.lod_area_m2 += a;
      lod_counted[i] = a;
      lod_random_var += (a * s) * (a * s);
    }
  }
  if (o.mask && v.mask_area_m2 == 0) throw InputError({}, "the mask polygon lies outside the raster");
  if (v.valid_area_m2 == 0) throw InputError({}, o.mask ? "the raster has no data inside the mask polygon" : "the raster has no data");
  v.net_m3 = v.fill_m3 - v.cut_m3;
  v.coverage = v.valid_area_m2 / v.mask_area_m2;
  v.incomplete = v.coverage < o.min_coverage;
  v.lod_net_m3 = v.lod_fill_m3 - v.lod_cut_m3;
  v.mean_lod_m = lod_sum / v.valid_area_m2;
  // The gap term, over the valid cells (and over the significant ones for the LoD volume).
  double gap_var = 0.0, lod_gap_var = 0.0;
  for (const auto* b : {&o.bridged_before, &o.bridged_after})
    if (*b) gap_var += gap_variance(**b, counted), lod_gap_var += gap_variance(**b, lod_counted);
  v.sigma = combine(random_var, v.valid_area_m2, ac, gap_var, counted, dod, o);
  v.lod_sigma = v.lod_area_m2 > 0 ? combine(lod_random_var, v.lod_area_m2, ac, lod_gap_var, lod_counted, dod, o) : VolumeUncertainty{};
  return v;
}

}  // namespace pitlab::estimators
