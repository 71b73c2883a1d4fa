// pitlab info FILE: what is in a point cloud (PLY/CSV/XYZ) or GeoTIFF raster.
#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <memory>

#include "command.hpp"
#include "pitlab/core/cloud_io.hpp"
#include "pitlab/core/csv.hpp"
#include "pitlab/core/gcp_io.hpp"
#include "pitlab/core/polygon_io.hpp"
#include "pitlab/core/raster_io.hpp"
#include "pitlab/core/text.hpp"

namespace pitlab::cli {
namespace {

// A CSV whose header starts "id,role" is a GCP list, not a cloud.
bool is_gcp_csv(const std::string& path) {
  if (lower_extension(path) != ".csv" || !std::filesystem::exists(path)) return false;
  CsvReader csv(path, ',');
  return csv.next() && csv.fields().size() >= 2 && csv.fields()[0] == "id" && csv.fields()[1] == "role";
}

void print_cloud(const std::string& path, const PointCloud& c, const std::string& format) {
  fmt::print("file:   {}\nformat: {}\npoints: {}\nframe:  {}\n", path, format, c.size(), c.frame.to_string());
  const Bounds3 b = c.bounds();
  if (!b.empty()) {
    for (int a = 0; a < 3; ++a)
      fmt::print("{}:      [{:.4f}, {:.4f}]  extent {:.4f}\n", "xyz"[a], b.min[a], b.max[a], b.max[a] - b.min[a]);
  }
  std::string attrs;
  if (c.has_normals()) attrs += " normals";
  if (c.has_colors()) attrs += " colours";
  fmt::print("attributes:{}\n", attrs.empty() ? " none" : attrs);
  for (const auto& f : c.fields) {
    double lo = INFINITY, hi = -INFINITY;
    std::size_t nan = 0;
    for (double v : f.values) {
      if (std::isnan(v)) ++nan;
      else lo = std::min(lo, v), hi = std::max(hi, v);
    }
    fmt::print("field:  {} ({}) [{}, {}]{}\n", f.name, ply_type_name(f.storage), lo, hi,
               nan ? fmt::format(" {} NaN", nan) : "");
  }
}

void print_raster(const std::string& path, const Raster& r) {
  const auto& t = r.transform;
  fmt::print("file:   {}\nformat: GeoTIFF\nsize:   {} x {} cells\ncell:   {} x {}\nframe:  {}\n", path, r.width,
             r.height, t.cell_width, std::abs(t.cell_height), r.frame.to_string());
  fmt::print("x:      [{:.4f}, {:.4f}]\ny:      [{:.4f}, {:.4f}]\n", t.origin_x, t.origin_x + r.width * t.cell_width,
             std::min(t.origin_y, t.origin_y + r.height * t.cell_height),
             std::max(t.origin_y, t.origin_y + r.height * t.cell_height));
  double lo = INFINITY, hi = -INFINITY;
  for (double v : r.values)
    if (!std::isnan(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  const std::size_t valid = r.valid_count();
  fmt::print("valid:  {} of {} cells\n", valid, r.values.size());
  if (valid) fmt::print("values: [{}, {}]\n", lo, hi);
}

void print_gcps(const std::string& path, const GcpSet& s) {
  fmt::print("file:   {}\nformat: GCP CSV\nframe:  {}\ncontrol points: {}\ncheck points:   {}\n", path,
             s.frame.to_string(), s.with_role(GcpRole::Control).size(), s.with_role(GcpRole::Check).size());
  for (const auto& g : s.points)
    fmt::print("  {:<8} {:<7} {:.4f} {:.4f} {:.4f}  sigma {:.3f} {:.3f} {:.3f}\n", g.id, to_string(g.role),
               g.position.x(), g.position.y(), g.position.z(), g.sigma_m.x(), g.sigma_m.y(), g.sigma_m.z());
}

void print_polygon(const std::string& path, const Polygon& p) {
  fmt::print("file:   {}\nformat: polygon\nframe:  {}\nvertices: {} outer, {} holes\narea:   {:.4f}\n", path,
             p.frame.to_string(), p.outer.size(), p.holes.size(), p.area());
}

}  // namespace

Runner add_info(CLI::App& app) {
  auto* sub = app.add_subcommand("info", "print what a cloud, raster, GCP list or polygon holds: counts, bounds, fields, frame");
  auto path = std::make_shared<std::string>();
  auto frame = std::make_shared<std::string>();
  auto drop_invalid = std::make_shared<bool>(false);
  sub->add_option("FILE", *path, "point cloud (.ply .las .csv .xyz .txt), raster (.tif), GCP CSV or polygon (.geojson)")->required();
  sub->add_option("--frame", *frame, "frame to assume when the file names none, e.g. UTM35N or ENU(39.13,27.58,250)");
  sub->add_flag("--drop-invalid", *drop_invalid,
                "describe a cloud without its points with NaN/infinite coordinates (counted in a warning) instead of failing, "
                "as convert does");
  return [path, frame, drop_invalid]() {
    const std::string ext = lower_extension(*path);
    if (ext == ".tif" || ext == ".tiff") {
      print_raster(*path, read_geotiff(*path));
      return 0;
    }
    if (ext == ".geojson" || ext == ".json") {
      print_polygon(*path, read_polygon(*path));
      return 0;
    }
    if (is_gcp_csv(*path)) {
      const GcpSet g = read_gcp_csv(*path);
      // As for a cloud: a header without rows is no survey (issue 28).
      if (g.points.empty()) throw InputError({*path}, "the GCP file holds a header and no points");
      print_gcps(*path, g);
      return 0;
    }
    CloudReadOptions options;
    options.drop_invalid = *drop_invalid;  // as convert: a cloud that other commands refuse is not described as valid
    if (!frame->empty()) options.default_frame = frame_option(*frame, "--frame");
    const PointCloud c = read_cloud(*path, options);
    std::string format = "CSV";
    if (cloud_format_of(*path) == CloudFormat::Ply) format = std::string("PLY ") + to_string(read_ply_header(*path).format);
    if (cloud_format_of(*path) == CloudFormat::Las) format = "LAS";
    print_cloud(*path, c, format);
    return 0;
  };
}

}  // namespace pitlab::cli
