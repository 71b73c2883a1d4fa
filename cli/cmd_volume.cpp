// pitlab volume --before A --after B [--mask MASK] -o DIR: cut, fill and net volume of the DEM of
// difference (estimators/volume.hpp) with LoD thresholding and its uncertainty; or the volume of
// one surface against a plane (--after S --plane Z: a pool below its deck, a stockpile above its
// base). A and B are DEM GeoTIFFs or point clouds, gridded on one snapped grid at --res.
// Writes DIR/volume.json and DIR/dod.tif.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>

#include "command.hpp"
#include "pitlab/core/atomic_file.hpp"
#include "pitlab/core/cloud_io.hpp"
#include "pitlab/core/config.hpp"
#include "pitlab/core/error.hpp"
#include "pitlab/core/median.hpp"
#include "pitlab/core/polygon_io.hpp"
#include "pitlab/core/raster_io.hpp"
#include "pitlab/core/text.hpp"
#include "pitlab/estimators/dem.hpp"
#include "pitlab/estimators/records.hpp"
#include "pitlab/estimators/volume.hpp"

namespace pitlab::cli {
namespace {

namespace fs = std::filesystem;

struct VolumeArgs {
  std::string before, after, mask, out, frame, sigma_before, sigma_after, plane_outside, stable, stable_outside, counts_before, counts_after;
  int ranges = 2;
  std::optional<double> stable_buffer;  // metres; default two DoD cells
  bool correct_bias = false;
  std::vector<std::string> systematic_from;
  std::optional<double> plane;
  double res = 0.0;
  estimators::VolumeOptions o;
};

// A sigma option: a number of metres or a GeoTIFF path.
void sigma_option(const std::string& text, double* constant, std::optional<Raster>* raster, const char* option) {
  if (text.empty()) return;
  try {
    std::size_t used = 0;
    *constant = std::stod(text, &used);
    if (used == text.size()) return;
  } catch (const std::exception&) {
  }
  if (!is_geotiff_path(text)) throw Error(fmt::format("{}: '{}' is neither a number of metres nor a GeoTIFF", option, text));
  *raster = read_geotiff(text);
}

// The vertical 1-sigma a record states for the datum of its surface, averaged over an area whose
// centroid is `at` (m, the record's frame; z the surface's mean height there): for georef.json
// with a `datum` covariance (GCP-BA: the adjusted block's similarity about its tie points'
// centroid c), the block's mean vertical displacement over the area, t_z + omega_x (y - c_y) -
// omega_y (x - c_x) + ln_s (z - c_z), through its 7 x 7 covariance; otherwise its `datum_sigma_m`
// (the control's datum uncertainty); for icp.json (an epoch aligned onto another) the alignment's
// mean vertical displacement over the area, t_z + omega_x (y - c_y) - omega_y (x - c_x) about ICP's
// centre c, propagated through its 6 x 6 covariance: a tilt counts by the area's lever arm to the
// ground ICP paired on (an older icp.json without a covariance: its t_z sigma). With `minus` (the
// centroid of stable ground whose mean offset was subtracted, --correct-bias), the sigma of the
// difference between the two areas' displacements: a translation (georef.json's datum, ICP's t_z)
// cancels, tilts (and the datum's scale) count by the lever arm between the areas. Throws
// InputError naming the file otherwise.
double vertical_sigma_of(const fs::path& path, const Eigen::Vector3d& at, const std::optional<Eigen::Vector3d>& minus = std::nullopt) {
  const nlohmann::json j = read_json(path);
  const std::string schema = j.value("schema", "");
  const nlohmann::json* s = nullptr;
  if (schema == "pitlab.georef" && j.contains("datum_sigma_m")) s = &j["datum_sigma_m"];
  if (schema == "pitlab.icp" && j.contains("uncertainty") && j["uncertainty"].contains("sigma_translation_m"))
    s = &j["uncertainty"]["sigma_translation_m"];
  if (!s || !s->is_array() || s->size() != 3 || !(*s)[2].is_number())
    throw InputError({path.string()}, "--systematic-from: neither a georef.json with datum_sigma_m nor an icp.json with uncertainty.sigma_translation_m");
  auto propagate = [&](const auto& c, const auto& jac, const char* field) {
    const double v = jac.dot(c * jac);
    if (!(v >= 0.0) || !std::isfinite(v)) throw InputError({path.string(), 0, 0, field}, "not positive semi-definite");
    return std::sqrt(v);
  };
  auto centre_of = [&](const nlohmann::json& c, const char* field) {
    if (!c.is_array() || c.size() != 3 || !c[0].is_number() || !c[1].is_number() || !c[2].is_number())
      throw InputError({path.string(), 0, 0, field}, "not a point [x, y, z]");
    return Eigen::Vector3d(c[0].get<double>(), c[1].get<double>(), c[2].get<double>());
  };
  if (schema == "pitlab.georef" && j.contains("datum") && j["datum"].contains("covariance")) {
    const Eigen::Matrix<double, 7, 7> c = square_matrix(j["datum"]["covariance"], 7, path, "datum.covariance");
    const Eigen::Vector3d from = minus ? *minus : centre_of(j["datum"].value("centre_m", nlohmann::json()), "datum.centre_m");
    const Eigen::Vector3d d = at - from;
    Eigen::Matrix<double, 7, 1> jac;
    jac << d.y(), -d.x(), 0.0, 0.0, 0.0, minus ? 0.0 : 1.0, std::isfinite(d.z()) ? d.z() : 0.0;
    return propagate(c, jac, "datum.covariance");
  }
  if (schema == "pitlab.icp") {
    const nlohmann::json& u = j["uncertainty"];
    if (u.contains("covariance") && u.contains("centre_m")) {
      const Eigen::Matrix<double, 6, 6> c = square_matrix(u["covariance"], 6, path, "uncertainty.covariance");
      const Eigen::Vector3d from = minus ? *minus : centre_of(u["centre_m"], "uncertainty.centre_m");
      Eigen::Matrix<double, 6, 1> jac;
      jac << at.y() - from.y(), -(at.x() - from.x()), 0.0, 0.0, 0.0, minus ? 0.0 : 1.0;
      return propagate(c, jac, "uncertainty.covariance");
    }
  }
  if (minus && schema == "pitlab.georef") return 0.0;
  return (*s)[2].get<double>();
}

// Centroid of the DoD's cells with a value (inside the mask, weighted by the share of each cell
// inside it): where the volume's mean height difference is taken; z the mean height of `surface`
// there (NaN where it has none), for a datum's scale.
Eigen::Vector3d area_centroid(const Raster& dod, const std::optional<Polygon>& mask, const Raster& surface) {
  const std::optional<Raster> w = mask ? std::optional<Raster>(estimators::mask_fractions(dod, *mask)) : std::nullopt;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  double n = 0.0, z = 0.0, nz = 0.0;
  for (int r = 0; r < dod.height; ++r)
    for (int c = 0; c < dod.width; ++c) {
      const double f = w ? w->at(c, r) : 1.0;
      if (std::isnan(dod.at(c, r)) || !(f > 0.0)) continue;
      const Eigen::Vector2d xy = dod.transform.cell_center(c, r);
      sum += f * xy, n += f;
      if (const double h = surface.value_at(xy); std::isfinite(h)) z += f * h, nz += f;
    }
  const Eigen::Vector2d xy = n > 0.0 ? Eigen::Vector2d(sum / n) : dod.transform.cell_center(dod.width / 2.0, dod.height / 2.0);
  return {xy.x(), xy.y(), nz > 0.0 ? z / nz : std::numeric_limits<double>::quiet_NaN()};
}

}  // namespace

Runner add_volume(CLI::App& app) {
  auto* sub = app.add_subcommand("volume", "cut/fill/net volume of a DEM of difference, or of a surface against a plane");
  auto a = std::make_shared<VolumeArgs>();
  sub->add_option("--after", a->after, "later surface (DEM GeoTIFF, or a cloud gridded at --res)")->required();
  auto* before = sub->add_option("--before", a->before, "earlier surface (DEM GeoTIFF, or a cloud)");
  sub->add_option("--plane", a->plane, "instead of --before: a horizontal plane at this height (m)")->excludes(before);
  sub->add_option("--mask", a->mask, "mask polygon (GeoJSON or CSV), e.g. the mine contour");
  sub->add_option("--plane-outside", a->plane_outside,
                  "with --plane: the plane's height is instead the median of the --after DEM's cells outside this polygon (and inside --mask): "
                  "a reference surveyed with the surface, e.g. a pool's deck");
  sub->add_option("-o,--out", a->out, "output directory")->required();
  sub->add_option("--res", a->res, "cell size for clouds, metres (seed 000: 0.1)")->check(CLI::PositiveNumber);
  sub->add_option("--frame", a->frame, "frame of inputs whose files name none");
  sub->add_option("--sigma-before", a->sigma_before, "1-sigma of the earlier DEM per cell: metres or a GeoTIFF");
  sub->add_option("--sigma-after", a->sigma_after, "1-sigma of the later DEM per cell: metres or a GeoTIFF");
  sub->add_option("--counts-before", a->counts_before,
                  "points per cell of the earlier DEM (pitlab dem --counts): its cells with a value and no point are bridged, and their "
                  "height uncertainty enters the gap term");
  sub->add_option("--counts-after", a->counts_after, "the same for the later DEM (or the one surface with --plane)");
  sub->add_option("--lod-t,--lod", a->o.lod_t, "level of detection = t x sigma_dz (1.96: 95 %; 0: none)")->check(CLI::NonNegativeNumber);
  sub->add_option("--correlated-sigma", a->o.correlated_sigma_m, "spatially correlated error, 1-sigma, m");
  sub->add_option("--correlation-range", a->o.correlation_range_m, "its range, m (spherical variogram)");
  auto* st = sub->add_option("--stable", a->stable,
                              "stable ground: a polygon (GeoJSON/CSV) or a GeoTIFF whose cells > 0 are stable; the DoD's values there are its "
                              "errors, and their variogram gives the random and correlated terms");
  sub->add_option("--stable-outside", a->stable_outside,
                  "instead: polygon of the change; the stable ground is the rest of --mask (or of the DoD)")
      ->excludes(st);
  sub->add_flag("--correct-bias", a->correct_bias,
                "with --stable(-outside): subtract the stable ground's mean DoD from every cell (the vertical step of co-registration on "
                "stable terrain, Nuth & Kaab 2011); the terms then state the error left: the area's mean error minus the stable ground's");
  sub->add_option("--stable-buffer", a->stable_buffer,
                  "leave out stable cells within this distance (m) of the change or of the stable polygon's edge, where ramps of the "
                  "gridding across walls and faces lie (default: two DoD cells)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--variogram-ranges", a->ranges, "spherical ranges fitted to the stable ground's variogram (1 or 2)")->check(CLI::Range(1, 2));
  sub->add_option("--min-coverage", a->o.min_coverage,
                  "share of the area that must have data (0-1); below it the volume is flagged incomplete (default 0.95)")
      ->check(CLI::Range(0.0, 1.0));
  auto* sys = sub->add_option("--systematic-sigma", a->o.systematic_sigma_m, "vertical bias common to the area, 1-sigma, m");
  sub->add_option("--systematic-from", a->systematic_from,
                  "instead: the vertical datum sigma stated by georef.json (GCP-BA: its datum covariance at the area; else datum_sigma_m) or icp.json files, in "
                  "quadrature (one per epoch not aligned onto another)")
      ->excludes(sys);
  return [a]() {
    if (a->before.empty() && !a->plane) throw Error("volume: give --before (a second surface) or --plane (a height)");
    estimators::VolumeOptions o = a->o;
    sigma_option(a->sigma_before, &o.sigma_before_m, &o.sigma_before, "--sigma-before");
    sigma_option(a->sigma_after, &o.sigma_after_m, &o.sigma_after, "--sigma-after");
    if (const std::string p = o.problem(); !p.empty()) throw Error("volume: " + p);
    const bool clouds = !is_geotiff_path(a->after) || (!a->before.empty() && !is_geotiff_path(a->before));
    if (clouds && !(a->res > 0)) throw Error("volume: point-cloud inputs need --res (the DEM cell size, m)");
    CloudReadOptions ro;
    if (!a->frame.empty()) ro.default_frame = frame_option(a->frame, "--frame");
    // Clouds are gridded (TIN) on one grid snapped to --res, so the epochs share cells.
    auto surface = [&](const std::string& path) {
      if (is_geotiff_path(path)) return read_geotiff(path);
      estimators::DemOptions d;
      d.resolution_m = a->res;
      return estimators::grid_dem(read_cloud(path, ro), d).heights;
    };
    const Raster after = surface(a->after);
    if (!a->plane_outside.empty()) {
      if (!a->plane) throw Error("volume: --plane-outside needs --plane (the plane it replaces)");
      const Polygon outside = read_polygon(a->plane_outside, after.frame);
      const std::optional<Polygon> within = a->mask.empty() ? std::nullopt : std::optional<Polygon>(read_polygon(a->mask, after.frame));
      std::vector<double> z;
      for (int r = 0; r < after.height; ++r)
        for (int c = 0; c < after.width; ++c) {
          const double h = after.at(c, r);
          const Eigen::Vector2d xy = after.transform.cell_center(c, r);
          if (!std::isnan(h) && !outside.contains(xy) && (!within || within->contains(xy))) z.push_back(h);
        }
      if (z.size() < 10) throw Error(fmt::format("volume: --plane-outside {}: {} DEM cells outside it, too few for a plane", a->plane_outside, z.size()));
      a->plane = upper_median(z);
      fmt::print("plane:   z = {:.4f} m, the median of {} cells outside {}\n", *a->plane, z.size(), a->plane_outside);
    }
    const std::optional<Raster> before = a->plane ? std::nullopt : std::optional<Raster>(surface(a->before));
    Raster dod = a->plane ? estimators::minus_plane(after, *a->plane) : estimators::dem_difference(after, *before);
    // Bridged cells: the DEMs' points per cell, on the DoD's grid (DEMs gridded with --like).
    auto bridged = [&](const std::string& counts, const Raster& dem, const char* option) -> std::optional<Raster> {
      if (counts.empty()) return std::nullopt;
      if (!is_geotiff_path(counts)) throw Error(fmt::format("volume: {} {}: not a GeoTIFF (write it with pitlab dem --counts)", option, counts));
      const Raster c = read_geotiff(counts);
      if (c.width != dod.width || c.height != dod.height || dem.width != dod.width || dem.height != dod.height)
        throw Error(fmt::format("volume: {} {}: its grid ({} x {}) is not the DoD's ({} x {}); grid the DEMs on one grid (pitlab dem --like)",
                                option, counts, c.width, c.height, dod.width, dod.height));
      return estimators::bridged_sigma(dem, c);
    };
    if (a->plane && !a->counts_before.empty()) throw Error("volume: --counts-before needs --before (with --plane there is one surface: --counts-after)");
    o.bridged_after = bridged(a->counts_after, after, "--counts-after");
    if (before) o.bridged_before = bridged(a->counts_before, *before, "--counts-before");
    if (a->correct_bias && a->stable.empty() && a->stable_outside.empty()) throw Error("volume: --correct-bias needs --stable or --stable-outside");
    if (!a->mask.empty()) o.mask = read_polygon(a->mask, dod.frame);
    const Eigen::Vector3d at = area_centroid(dod, o.mask, after);
    auto systematic_from = [&](const std::optional<Eigen::Vector3d>& minus) {
      double ss = 0.0;
      for (const auto& f : a->systematic_from) ss += std::pow(vertical_sigma_of(f, at, minus), 2);
      return std::sqrt(ss);
    };
    if (!a->systematic_from.empty()) o.systematic_sigma_m = systematic_from(std::nullopt);
    nlohmann::json stable_record;
    if (!a->stable.empty() || !a->stable_outside.empty()) {
      // Stable cells: wholly inside the area (the mask, or the whole DoD) and wholly inside
      // --stable, or outside --stable-outside's change.
      Raster stable;
      if (!a->stable_outside.empty()) {
        stable = estimators::mask_fractions(dod, read_polygon(a->stable_outside, dod.frame));
        for (double& x : stable.values) x = 1.0 - x;
      } else if (is_geotiff_path(a->stable)) {
        // A raster of stable ground (cells > 0), sampled at the DoD's cell centres.
        const Raster s = read_geotiff(a->stable);
        if (!(s.frame == dod.frame)) throw InputError({a->stable}, "--stable: the raster's frame is not the DoD's");
        stable = Raster::filled(dod.width, dod.height, dod.transform, dod.frame, 0.0);
        for (int r = 0; r < dod.height; ++r)
          for (int c = 0; c < dod.width; ++c)
            if (s.value_at(dod.transform.cell_center(c, r)) > 0) stable.at(c, r) = 1.0;
      } else {
        stable = estimators::mask_fractions(dod, read_polygon(a->stable, dod.frame));
      }
      for (double& x : stable.values) x = x >= 1.0 - 1e-9 ? 1.0 : 0.0;  // wholly stable cells
      const double buffer = a->stable_buffer.value_or(2.0 * std::sqrt(dod.transform.cell_area()));
      stable = estimators::eroded(stable, buffer);
      Raster w = o.mask ? estimators::mask_fractions(dod, *o.mask) : Raster::filled(dod.width, dod.height, dod.transform, dod.frame, 1.0);
      for (std::size_t i = 0; i < w.values.size(); ++i) w.values[i] = std::min(w.values[i], stable.values[i]) >= 1.0 - 1e-9 ? 1.0 : 0.0;
      estimators::VariogramOptions vo;
      vo.ranges = a->ranges;
      const auto e = estimators::empirical_variogram(dod, &w, vo);
      o.dod_error = estimators::fit_variogram(e, a->ranges);
      std::vector<double> z;
      Eigen::Vector3d stable_centroid = Eigen::Vector3d::Zero();
      double stable_heights = 0.0;
      for (std::size_t i = 0; i < dod.values.size(); ++i)
        if (w.values[i] > 0 && std::isfinite(dod.values[i])) {
          z.push_back(dod.values[i]);
          const Eigen::Vector2d xy = dod.transform.cell_center(static_cast<double>(i % dod.width), static_cast<double>(i / dod.width));
          stable_centroid.head<2>() += xy;
          if (const double h = after.value_at(xy); std::isfinite(h)) stable_centroid.z() += h, stable_heights += 1.0;
        }
      if (!z.empty()) stable_centroid.head<2>() /= static_cast<double>(z.size());
      stable_centroid.z() = stable_heights > 0 ? stable_centroid.z() / stable_heights : std::numeric_limits<double>::quiet_NaN();
      double mean = 0;
      for (double x : z) mean += x;
      mean /= static_cast<double>(z.size());
      const double median = upper_median(z);
      const double area = static_cast<double>(z.size()) * dod.transform.cell_area();
      stable_record = {{"polygon", a->stable.empty() ? a->stable_outside : a->stable},
                       {"polygon_is", a->stable.empty() ? "the change: stable = the rest of the area" : "the stable ground"},
                       {"buffer_m", buffer},
                       {"cells", z.size()},
                       {"area_m2", area},
                       {"mean_m", mean},
                       {"median_m", median},
                       {"empirical_variogram", estimators::empirical_variogram_record(e)}};
      fmt::print("stable:  {} cells ({:.1f} m^2): DoD mean {:+.4f} m, median {:+.4f} m, sd {:.4f} m; variogram nugget sd {:.4f} m", z.size(),
                 area, mean, median, std::sqrt(e.variance_m2), std::sqrt(o.dod_error->nugget_m2));
      for (const auto& k : o.dod_error->components) fmt::print(", range {:.3g} m sd {:.4f} m", k.range_m, std::sqrt(k.sill_m2));
      fmt::print("\n");
      // The offset's uncertainty as an estimate of the bias: the error of the stable ground's
      // mean by its own variogram (its cells and area). The mean, not the median (Nuth & Kaab's,
      // xDEM's default): the volume sums the stable cells too, and the offset that makes them sum
      // to zero is their mean; a median leaves (mean - median) x their area (+50 m^3 on the ray-cast
      // pit, whose stable errors are skewed: steep faces).
      const double sigma = std::sqrt(estimators::mean_error_variance(*o.dod_error, area, static_cast<double>(z.size())));
      {
        // Whether the stated terms allow the stable ground's offset (issue 26: say so in words
        // where a statement does not hold): unchanged ground should lie within the systematic
        // term and its own mean's error of zero; if not, the surface (or the datum) carries a
        // bias the stated sigma does not hold.
        const double stated = std::hypot(sigma, o.systematic_sigma_m);
        const double zs = stated > 0 ? mean / stated : std::numeric_limits<double>::infinity();
        const bool holds = std::abs(zs) <= 1.96 || a->correct_bias;
        const std::string words =
            a->correct_bias ? "the offset is subtracted (--correct-bias)"
            : holds ? fmt::format("the stable ground's offset ({:+.4f} m, {:.2f} sigma of the stated terms) is within what they allow", mean, zs)
                    : fmt::format("the stable ground lies {:+.4f} m off, {:.1f} sigma of the stated terms: the surface or its datum carries a bias "
                                  "the stated uncertainty does not hold; --correct-bias removes it",
                                  mean, zs);
        stable_record["consistency"] = {{"mean_m", mean}, {"stated_sigma_m", stated}, {"sigmas", zs}, {"holds", holds}, {"statement", words}};
        if (!holds) spdlog::warn("volume: {}", words);
      }
      if (a->correct_bias) {
        for (double& x : dod.values)
          if (std::isfinite(x)) x -= mean;
        // The offset measured on the stable ground replaces the datum's and the alignment's
        // translation sigmas (it is what they describe); what it cannot see is a tilt's difference
        // between the stable ground and the area, and its own error.
        const double remaining = a->systematic_from.empty() ? o.systematic_sigma_m : systematic_from(stable_centroid);
        stable_record["systematic_before_correction_m"] = o.systematic_sigma_m;
        stable_record["systematic_remaining_m"] = remaining;
        stable_record["centroid_m"] = {stable_centroid.x(), stable_centroid.y()};
        // The offset's own error and the area's are one difference of means (they share the
        // long-range error), stated as the random and correlated terms.
        o.systematic_sigma_m = remaining;
        o.bias_reference = w;
        for (std::size_t i = 0; i < w.values.size(); ++i)
          if (!std::isfinite(dod.values[i])) o.bias_reference->values[i] = 0.0;
        stable_record["bias_correction_m"] = -mean;
        stable_record["bias_sigma_m"] = sigma;
        fmt::print("bias:    {:+.4f} m subtracted from every cell (the stable ground's mean, 1 sigma {:.4f} m alone); the random and "
                   "correlated terms are of the area's mean error minus the stable ground's, the systematic term {:.4f} m the stated "
                   "alignment's tilt between them (was {:.4f} m)\n",
                   mean, sigma, remaining, stable_record["systematic_before_correction_m"].get<double>());
      }
    }
    const estimators::VolumeResult v = estimators::volume(dod, o);

    const fs::path out = a->out;
    fs::create_directories(out);
    nlohmann::json j = estimators::volume_record(v, o, dod.frame);
    j["inputs"] = {{"after", a->after}, {"before", a->plane ? nlohmann::json(nullptr) : nlohmann::json(a->before)},
                   {"plane_m", a->plane ? nlohmann::json(*a->plane) : nlohmann::json(nullptr)},
                   {"plane_from", a->plane_outside.empty() ? nlohmann::json(nullptr) : nlohmann::json("median of the DEM outside " + a->plane_outside)},
                   {"mask", a->mask},
                   {"systematic_from", a->systematic_from},
                   {"cell_m", dod.transform.cell_width}};
    if (!stable_record.is_null()) j["stable_ground"] = stable_record;
    write_text_atomically(out / "volume.json", j.dump(1) + "\n");
    write_geotiff(out / "dod.tif", dod);
    fmt::print("volume over {:.1f} m^2 ({:.1f} m^2 without data: {:.1f} % covered{}){}:\n", v.valid_area_m2, v.nodata_area_m2, 100.0 * v.coverage,
               v.incomplete ? ", INCOMPLETE" : "", o.mask ? " inside the mask" : "");
    fmt::print("  cut {:.3f} m^3, fill {:.3f} m^3, net {:+.3f} m^3 +- {:.3f} m^3 (1 sigma: random {:.3f}, correlated {:.3f}, systematic {:.3f}, "
               "gap {})\n",
               v.cut_m3, v.fill_m3, v.net_m3, v.sigma.total_m3, v.sigma.random_m3, v.sigma.correlated_m3, v.sigma.systematic_m3,
               o.bridged_before || o.bridged_after ? fmt::format("{:.3f} over {:.1f} m^2 bridged", v.sigma.gap_m3, v.bridged_area_m2)
                                                   : std::string("not known: no --counts"));
    if (v.mean_lod_m > 0)
      fmt::print("  beyond LoD ({:.3f} m mean, t = {}): cut {:.3f} m^3, fill {:.3f} m^3, net {:+.3f} m^3 over {:.1f} m^2\n", v.mean_lod_m,
                 v.lod_t, v.lod_cut_m3, v.lod_fill_m3, v.lod_net_m3, v.lod_area_m2);
    if (a->plane) fmt::print("  below the plane z = {} m: {:.3f} m^3; above it: {:.3f} m^3\n", *a->plane, v.cut_m3, v.fill_m3);
    if (v.incomplete)
      spdlog::warn("volume: INCOMPLETE: {:.1f} % of the area ({:.1f} m^2) has no data and counts for nothing; change under those holes "
                "is missing from the net (below --min-coverage {:g}; fill the holes or bridge them, e.g. pitlab dem --max-edge)",
                100.0 * (1.0 - v.coverage), v.nodata_area_m2, o.min_coverage);
    fmt::print("wrote {}\n", (out / "volume.json").string());
    return 0;
  };
}

}  // namespace pitlab::cli
