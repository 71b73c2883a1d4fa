#include "pitlab/estimators/dem.hpp"

#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include <fmt/format.h>

#include "pitlab/core/error.hpp"

namespace pitlab::estimators {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_2<double, K>;  // info: height
using Tds = CGAL::Triangulation_data_structure_2<Vb>;
using Delaunay = CGAL::Delaunay_triangulation_2<K, Tds>;

// Cell (col, row) of a point, or false when outside the grid.
bool cell_of(const Grid& g, double x, double y, int* col, int* row) {
  const Eigen::Vector2d cr = g.transform.col_row({x, y});
  const double c = std::floor(cr.x()), r = std::floor(cr.y());
  if (c < 0 || r < 0 || c >= g.width || r >= g.height) return false;
  *col = static_cast<int>(c), *row = static_cast<int>(r);
  return true;
}

// Cells [c0, c1] x [r0, r1] (inclusive) of a raster: the part one tile writes.
struct Window {
  int c0, c1, r0, r1;
};

// Linear interpolation on the Delaunay triangulation of `pts` (coordinates relative to the grid
// origin), written cell centre by cell centre inside `win`.
void rasterise_triangulation(std::vector<std::pair<K::Point_2, double>>& pts, double max_edge, const Window& win, Raster& out) {
  Delaunay dt;
  dt.insert(pts.begin(), pts.end());  // spatially sorted insertion
  const double max_edge2 = max_edge * max_edge;
  const double cw = out.transform.cell_width, ch = out.transform.cell_height;
  for (auto f = dt.finite_faces_begin(); f != dt.finite_faces_end(); ++f) {
    const K::Point_2 &a = f->vertex(0)->point(), &b = f->vertex(1)->point(), &c = f->vertex(2)->point();
    if (CGAL::squared_distance(a, b) > max_edge2 || CGAL::squared_distance(b, c) > max_edge2 || CGAL::squared_distance(c, a) > max_edge2)
      continue;
    const double za = f->vertex(0)->info(), zb = f->vertex(1)->info(), zc = f->vertex(2)->info();
    const double minx = std::min({a.x(), b.x(), c.x()}), maxx = std::max({a.x(), b.x(), c.x()});
    const double miny = std::min({a.y(), b.y(), c.y()}), maxy = std::max({a.y(), b.y(), c.y()});
    // Cells whose centre (col + 0.5) cw lies in [minx, maxx]; rows likewise with ch < 0.
    const int c0 = std::max(win.c0, static_cast<int>(std::ceil(minx / cw - 0.5)));
    const int c1 = std::min(win.c1, static_cast<int>(std::floor(maxx / cw - 0.5)));
    const int r0 = std::max(win.r0, static_cast<int>(std::ceil(maxy / ch - 0.5)));
    const int r1 = std::min(win.r1, static_cast<int>(std::floor(miny / ch - 0.5)));
    if (c0 > c1 || r0 > r1) continue;
    const double det = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
    if (det == 0) continue;
    const double eps = -1e-12 * std::abs(det);
    for (int row = r0; row <= r1; ++row) {
      const double y = (row + 0.5) * ch;
      for (int col = c0; col <= c1; ++col) {
        const double x = (col + 0.5) * cw;
        const double wb = ((x - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (y - a.y()));
        const double wc = ((b.x() - a.x()) * (y - a.y()) - (x - a.x()) * (b.y() - a.y()));
        const double wa = det - wb - wc;
        // Inside when all three barycentric weights have det's sign.
        if (det > 0 ? (wa < eps || wb < eps || wc < eps) : (wa > -eps || wb > -eps || wc > -eps)) continue;
        out.at(col, row) = (wa * za + wb * zb + wc * zc) / det;
      }
    }
  }
}

// The TIN in tiles of kTile x kTile cells, triangulated in parallel, each from the points within
// its bounds grown by 2 x max_edge. A triangle of the whole cloud's Delaunay triangulation whose
// edges are all <= max_edge and that covers a tile's cell has its vertices within max_edge of the
// cell, and its empty circumcircle is empty of the tile's points too: it is a triangle of the
// tile's triangulation, so the tiles reproduce the global TIN wherever it is interpolated (bar
// slivers whose circumcircle reaches beyond the margin). Smaller triangulations also stay in
// cache and reuse their memory, which is most of the gain on one core.
void rasterise_tin(const PointCloud& cloud, double max_edge, Raster& out) {
  constexpr int kTile = 512;
  const GeoTransform& t = out.transform;
  const double margin_cells = 2 * max_edge / std::abs(t.cell_width);
  const bool one_tile = margin_cells > kTile / 2;
  const int tile = one_tile ? std::max(out.width, out.height) : kTile;
  const int tx = (out.width + tile - 1) / tile, ty = (out.height + tile - 1) / tile;
  std::vector<std::vector<std::uint32_t>> buckets(static_cast<std::size_t>(tx) * ty);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector2d cr = t.col_row(cloud.positions[i].head<2>());
    const int a0 = std::max(0, static_cast<int>(std::floor((cr.x() - margin_cells) / tile)));
    const int a1 = std::min(tx - 1, static_cast<int>(std::floor((cr.x() + margin_cells) / tile)));
    const int b0 = std::max(0, static_cast<int>(std::floor((cr.y() - margin_cells) / tile)));
    const int b1 = std::min(ty - 1, static_cast<int>(std::floor((cr.y() + margin_cells) / tile)));
    for (int b = b0; b <= b1; ++b)
      for (int a = a0; a <= a1; ++a) buckets[static_cast<std::size_t>(b) * tx + a].push_back(static_cast<std::uint32_t>(i));
  }
  tbb::parallel_for(std::size_t(0), buckets.size(), [&](std::size_t k) {
    std::vector<std::uint32_t>& idx = buckets[k];
    if (idx.size() < 3) return;
    std::vector<std::pair<K::Point_2, double>> pts;
    pts.reserve(idx.size());
    for (std::uint32_t i : idx) {
      const Eigen::Vector3d& p = cloud.positions[i];
      pts.emplace_back(K::Point_2(p.x() - t.origin_x, p.y() - t.origin_y), p.z());
    }
    std::vector<std::uint32_t>().swap(idx);
    const int a = static_cast<int>(k % static_cast<std::size_t>(tx)), b = static_cast<int>(k / static_cast<std::size_t>(tx));
    const Window win{a * tile, std::min(out.width, (a + 1) * tile) - 1, b * tile, std::min(out.height, (b + 1) * tile) - 1};
    rasterise_triangulation(pts, max_edge, win, out);
  });
}

void bin(const PointCloud& cloud, DemMethod method, Raster& out, const Raster& counts) {
  const Grid g = grid_of(out);
  if (method == DemMethod::Median) {
    std::vector<std::pair<std::size_t, double>> cz;
    cz.reserve(cloud.size());
    int col = 0, row = 0;
    for (const auto& p : cloud.positions)
      if (cell_of(g, p.x(), p.y(), &col, &row)) cz.emplace_back(static_cast<std::size_t>(row) * g.width + col, p.z());
    std::sort(cz.begin(), cz.end());
    for (std::size_t i = 0; i < cz.size();) {
      std::size_t j = i;
      while (j < cz.size() && cz[j].first == cz[i].first) ++j;
      const std::size_t n = j - i;
      // Sorted by (cell, z): the median is the middle value, or the mean of the middle two.
      out.values[cz[i].first] = n % 2 ? cz[i + n / 2].second : 0.5 * (cz[i + n / 2 - 1].second + cz[i + n / 2].second);
      i = j;
    }
    return;
  }
  int col = 0, row = 0;
  for (const auto& p : cloud.positions) {
    if (!cell_of(g, p.x(), p.y(), &col, &row)) continue;
    double& v = out.at(col, row);
    if (std::isnan(v)) {
      v = p.z();
    } else if (method == DemMethod::Mean) {
      v += p.z();
    } else if (method == DemMethod::Min) {
      v = std::min(v, p.z());
    } else {
      v = std::max(v, p.z());
    }
  }
  if (method == DemMethod::Mean)
    for (std::size_t i = 0; i < out.values.size(); ++i)
      if (counts.values[i] > 0) out.values[i] /= counts.values[i];
}

}  // namespace

const char* to_string(DemMethod m) {
  switch (m) {
    case DemMethod::Tin: return "tin";
    case DemMethod::Mean: return "mean";
    case DemMethod::Min: return "min";
    case DemMethod::Max: return "max";
    case DemMethod::Median: return "median";
  }
  return "?";
}

DemMethod dem_method_from_string(const std::string& name) {
  for (DemMethod m : {DemMethod::Tin, DemMethod::Mean, DemMethod::Min, DemMethod::Max, DemMethod::Median})
    if (name == to_string(m)) return m;
  throw InputError({}, fmt::format("unknown DEM method '{}' (tin, mean, min, max or median)", name));
}

Grid grid_of(const Raster& r) { return {r.transform, r.width, r.height}; }

Grid snapped_grid(const Eigen::Vector2d& min, const Eigen::Vector2d& max, double res, std::size_t max_cells) {
  if (!(res > 0) || !std::isfinite(res)) throw InputError({}, fmt::format("the resolution must be > 0 m, not {}", res));
  const double x0 = std::floor(min.x() / res) * res, y0 = std::floor(min.y() / res) * res;
  const double x1 = std::max(std::ceil(max.x() / res) * res, x0 + res), y1 = std::max(std::ceil(max.y() / res) * res, y0 + res);
  const double w = std::round((x1 - x0) / res), h = std::round((y1 - y0) / res);
  if (w * h > static_cast<double>(max_cells) || w > std::numeric_limits<int>::max() || h > std::numeric_limits<int>::max())
    throw InputError({}, fmt::format("a {} m grid over {:.0f} m x {:.0f} m has {:.3g} cells ({:.3g} GB per float64 raster); the limit is "
                                     "{:.3g} cells: choose a coarser resolution or raise the cell limit",
                                     res, x1 - x0, y1 - y0, w * h, w * h * 8e-9, static_cast<double>(max_cells)));
  return {{x0, y1, res, -res}, static_cast<int>(w), static_cast<int>(h)};
}

std::string DemOptions::problem() const {
  if (!(resolution_m > 0) || !std::isfinite(resolution_m)) return fmt::format("resolution must be > 0 m, not {}", resolution_m);
  if (!(max_edge_m >= 0)) return fmt::format("max_edge_m must be >= 0 (0 = automatic), not {}", max_edge_m);
  if (grid && (grid->width < 1 || grid->height < 1)) return "the given grid is empty";
  if (max_cells < 1) return "max_cells must be >= 1";
  return "";
}

Dem grid_dem(const PointCloud& cloud, const DemOptions& o) {
  if (const std::string p = o.problem(); !p.empty()) throw InputError({}, "DEM options: " + p);
  if (cloud.empty()) throw InputError({}, "the cloud has no points to grid");
  if (cloud.frame.is_geographic() || cloud.frame.kind() == FrameKind::Ecef)
    throw InputError({}, fmt::format("a DEM needs a map frame (ENU, UTM or a projected EPSG CRS), not {}; convert the cloud first",
                                     cloud.frame.to_string()));
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (!cloud.positions[i].allFinite()) throw InputError({}, fmt::format("point {} has a non-finite coordinate", i));
  const Bounds3 b = cloud.bounds();
  const Grid g = o.grid ? *o.grid : snapped_grid(b.min.head<2>(), b.max.head<2>(), o.resolution_m, o.max_cells);
  if (g.cells() > o.max_cells) throw InputError({}, fmt::format("the given grid has {} cells, above the limit of {}", g.cells(), o.max_cells));
  Dem dem;
  dem.points = cloud.size();
  dem.heights = Raster::filled(g.width, g.height, g.transform, cloud.frame);
  dem.counts = Raster::filled(g.width, g.height, g.transform, cloud.frame, 0.0);
  int col = 0, row = 0;
  for (const auto& p : cloud.positions)
    if (cell_of(g, p.x(), p.y(), &col, &row)) dem.counts.at(col, row) += 1;
  if (o.method == DemMethod::Tin) {
    const Eigen::Vector2d extent = (b.max - b.min).head<2>();
    const double spacing = std::sqrt(std::max(extent.x() * extent.y(), 1e-12) / static_cast<double>(cloud.size()));
    dem.max_edge_m = o.max_edge_m > 0 ? o.max_edge_m : std::max(5 * spacing, 3 * std::abs(g.transform.cell_width));
    if (cloud.size() >= 3) rasterise_tin(cloud, dem.max_edge_m, dem.heights);
  } else {
    bin(cloud, o.method, dem.heights, dem.counts);
  }
  return dem;
}

double sample_bilinear(const Raster& r, const Eigen::Vector2d& xy) {
  const Eigen::Vector2d cr = r.transform.col_row(xy) - Eigen::Vector2d(0.5, 0.5);  // relative to cell centres
  if (r.width < 2 || r.height < 2 || !cr.allFinite()) return kNaN;
  int c = static_cast<int>(std::floor(cr.x())), w = static_cast<int>(std::floor(cr.y()));
  // The last centre belongs to the cell pair before it.
  if (c == r.width - 1 && cr.x() == c) --c;
  if (w == r.height - 1 && cr.y() == w) --w;
  if (c < 0 || w < 0 || c + 1 >= r.width || w + 1 >= r.height) return kNaN;
  const double fx = cr.x() - c, fy = cr.y() - w;
  const double v00 = r.at(c, w), v10 = r.at(c + 1, w), v01 = r.at(c, w + 1), v11 = r.at(c + 1, w + 1);
  return (1 - fy) * ((1 - fx) * v00 + fx * v10) + fy * ((1 - fx) * v01 + fx * v11);  // NaN propagates
}

std::vector<ProfileSample> profile(const Raster& raster, const Ring& line, double spacing_m) {
  if (line.size() < 2) throw InputError({}, "a profile line needs at least 2 vertices");
  if (!(spacing_m > 0)) throw InputError({}, fmt::format("the profile spacing must be > 0 m, not {}", spacing_m));
  std::vector<ProfileSample> out;
  double start = 0;  // station of the current segment's first vertex
  double next = 0;   // next station to sample
  for (std::size_t i = 0; i + 1 < line.size(); ++i) {
    const Eigen::Vector2d a = line[i], d = line[i + 1] - line[i];
    const double len = d.norm();
    for (; next <= start + len; next += spacing_m) {
      const Eigen::Vector2d p = len > 0 ? Eigen::Vector2d(a + d * ((next - start) / len)) : a;
      out.push_back({next, p, sample_bilinear(raster, p)});
    }
    start += len;
  }
  if (out.empty() || out.back().station_m < start - 1e-9 * std::max(1.0, start))
    out.push_back({start, line.back(), sample_bilinear(raster, line.back())});
  return out;
}

}  // namespace pitlab::estimators
