#include "pitlab/reports/html.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "figures.hpp"
#include "pitlab/core/atomic_file.hpp"
#include "pitlab/core/error.hpp"
#include "pitlab/core/polygon_io.hpp"
#include "pitlab/core/quote.hpp"
#include "pitlab/core/raster_io.hpp"

namespace pitlab::reports {
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

std::string row(const std::string& label, const std::string& value, const std::string& unit) {
  return fmt::format("<tr><td class=\"l\">{}</td><td class=\"v\">{}</td><td class=\"l\">{}</td></tr>\n", label, value, unit);
}

std::vector<std::vector<Eigen::Vector2d>> polygon_rings(const Polygon& p) {
  std::vector<std::vector<Eigen::Vector2d>> out{p.outer};
  for (const auto& h : p.holes) out.push_back(h);
  return out;
}

std::string ring_data(const json& ring) {
  std::string d;
  for (const auto& p : ring) d += fmt::format("{} {}\n", p[0].get<double>(), p[1].get<double>());
  if (!ring.empty()) d += fmt::format("{} {}\n", ring[0][0].get<double>(), ring[0][1].get<double>());
  return d + "\n";
}

std::string ring_data(const std::vector<Eigen::Vector2d>& ring) {
  std::string d;
  for (const auto& p : ring) d += fmt::format("{} {}\n", p.x(), p.y());
  if (!ring.empty()) d += fmt::format("{} {}\n", ring.front().x(), ring.front().y());
  return d + "\n";
}

std::string flight_section(const json& r, const std::optional<Polygon>& mask) {
  const json& f = r.at("flight");
  std::string footprints, centres, extent = ring_data(r.at("scene").at("extent_m")), masks, control, check;
  for (const auto& s : f.at("shots")) {
    footprints += ring_data(s.at("footprint_m"));
    centres += fmt::format("{} {}\n", s.at("centre_m")[0].get<double>(), s.at("centre_m")[1].get<double>());
  }
  if (mask)
    for (const auto& ring : polygon_rings(*mask)) masks += ring_data(ring);
  if (r.at("scene").contains("targets_m"))
    for (const auto& t : r.at("scene").at("targets_m"))
      (t.at("role") == "check" ? check : control) += fmt::format("{} {} {}\n", t.at("enu_m")[0].get<double>(), t.at("enu_m")[1].get<double>(),
                                                                   t.at("id").get<std::string>());
  std::string plot = "plot 'footprints.dat' with lines lc rgb '#a0b4c8' lw 0.6 title 'image footprints', "
                     "'centres.dat' with linespoints lc rgb '#1f5fa0' pt 7 ps 0.5 lw 1 title 'camera centres (flight line)', "
                     "'extent.dat' with lines lc rgb '#000000' lw 2 title 'scene extent'";
  std::vector<std::pair<std::string, std::string>> data{{"footprints.dat", footprints}, {"centres.dat", centres}, {"extent.dat", extent}};
  if (!masks.empty()) plot += ", 'mask.dat' with lines lc rgb '#c03020' lw 2 title 'volume mask'", data.emplace_back("mask.dat", masks);
  if (!control.empty())
    plot += ", 'control.dat' using 1:2 with points pt 9 ps 1.6 lc rgb '#208020' title 'control points (GCPs)'", data.emplace_back("control.dat", control);
  if (!check.empty())
    plot += ", 'check.dat' using 1:2 with points pt 6 ps 1.6 lw 2 lc rgb '#d07000' title 'check points'", data.emplace_back("check.dat", check);
  const std::string chart = gnuplot_chart("set size ratio -1\nset key outside right top\nset xlabel 'east (m)'\nset ylabel 'north (m)'\nset grid\n" + plot,
                                          data, 950, 560, "flight plan and image footprints over the scene");
  std::string t = "<table>\n";
  t += row("images", num(find(f, "images")), "") + row("flight lines", num(find(f, "lines")), "");
  t += row("GSD as processed", num(find(f, "gsd_m")), "m") + row("GSD at full resolution", num(find(f, "gsd_full_resolution_m")), "m");
  t += row("forward / side overlap", num(find(f, "forward_overlap"), 2) + " / " + num(find(f, "side_overlap"), 2), "");
  t += row("line spacing", num(find(f, "line_spacing_m"), 2), "m") + row("flight length", num(find(f, "length_m"), 1), "m");
  t += row("area in &ge; 2 / &ge; 3 images", num(find(f, "coverage.at_least_2"), 3) + " / " + num(find(f, "coverage.at_least_3"), 3), "fraction");
  t += "</table>\n";
  return section("flight", "Flight plan", chart + t);
}

std::string targets_section(const json& r) {
  const json& pts = r.at("targets");
  double max_h = 0.0;
  for (const auto& p : pts) max_h = std::max(max_h, std::hypot(p["error_m"][0].get<double>(), p["error_m"][1].get<double>()));
  // Vectors scaled so the largest horizontal error draws 4 m long (a fraction of a small scene).
  const double scale = max_h > 0 ? 4.0 / max_h : 1.0;
  std::string control, check;
  std::string table = "<table>\n<tr><th class=\"l\">id</th><th class=\"l\">role</th><th>dx (m)</th><th>dy (m)</th><th>dz (m)</th><th>horizontal (m)</th></tr>\n";
  for (const auto& p : pts) {
    const double x = p["true_m"][0], y = p["true_m"][1], dx = p["error_m"][0], dy = p["error_m"][1], dz = p["error_m"][2];
    (p["role"] == "check" ? check : control) += fmt::format("{} {} {} {} {:+.3f}\n", x, y, dx * scale, dy * scale, dz);
    table += fmt::format("<tr><td class=\"l\">{}</td><td class=\"l\">{}</td><td>{:+.4f}</td><td>{:+.4f}</td><td>{:+.4f}</td><td>{:.4f}</td></tr>\n",
                         xml_escape(p["id"].get<std::string>()), xml_escape(p["role"].get<std::string>()), dx, dy, dz, std::hypot(dx, dy));
  }
  table += "</table>\n";
  std::string plot = "plot 'extent.dat' with lines lc rgb '#888888' lw 1 notitle";
  std::vector<std::pair<std::string, std::string>> data{{"extent.dat", ring_data(r.at("scene").at("extent_m"))}};
  if (!control.empty())
    plot += ", 'control.dat' using 1:2:3:4 with vectors head filled lw 2 lc rgb '#208020' title 'control points', "
            "'control.dat' using 1:2:5 with labels offset 0,-1 font ',9' tc rgb '#208020' notitle",
        data.emplace_back("control.dat", control);
  if (!check.empty())
    plot += ", 'check.dat' using 1:2:3:4 with vectors head filled lw 2 lc rgb '#d07000' title 'check points', "
            "'check.dat' using 1:2:5 with labels offset 0,-1 font ',9' tc rgb '#d07000' notitle",
        data.emplace_back("check.dat", check);
  const std::string chart =
      gnuplot_chart(fmt::format("set size ratio -1\nset key outside right top\nset xlabel 'east (m)'\nset ylabel 'north (m)'\nset grid\n"
                                "set title 'horizontal error vectors x {:.0f} (labels: vertical error dz, m)'\n{}",
                                scale, plot),
                    data, 950, 560, "target residual vectors");
  std::string acc = "<table>\n<tr><th class=\"l\">points</th><th>n</th><th>RMSE_x (m)</th><th>RMSE_y (m)</th><th>RMSE_H (m)</th><th>RMSE_V (m)</th>"
                    "<th>RMSE_H (GSD)</th><th>RMSE_V (GSD)</th></tr>\n";
  for (const char* k : {"check", "control"}) {
    if (!r.contains(k)) continue;
    const json& a = r.at(k);
    acc += fmt::format("<tr><td class=\"l\">{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n", k,
                       num(find(a, "n")), num(find(a, "rmse_x_m")), num(find(a, "rmse_y_m")), num(find(a, "rmse_h_m")), num(find(a, "rmse_v_m")),
                       num(find(a, "rmse_h_gsd"), 2), num(find(a, "rmse_v_gsd"), 2));
  }
  acc += "</table>\n<p class=\"note\">Errors are the georeferenced target centres minus their true positions (not the surveyed ones), "
         "so the check points' own survey error is part of the figures. Control points constrained the fit: their residuals are not an accuracy.</p>\n";
  return section("targets", "Control and check points", chart + acc + table);
}

std::string histogram_chart(const json& h, const std::string& xlabel, const std::string& alt) {
  const double lo = h.at("lower_m"), w = h.at("bin_width_m");
  std::string d;
  std::size_t i = 0;
  for (const auto& c : h.at("counts")) d += fmt::format("{} {}\n", lo + (static_cast<double>(i++) + 0.5) * w, c.get<long long>());
  return gnuplot_chart(fmt::format("set style fill solid 0.7 border lc rgb '#333333'\nset boxwidth {}\nset xlabel {}\nset ylabel 'cells'\n"
                                   "set grid ytics\nplot 'h.dat' using 1:2 with boxes lc rgb '#4a7fb0' notitle",
                                   w, gnuplot_string(xlabel)),
                       {{"h.dat", d}}, 700, 360, alt);
}

std::string dsm_section(const json& r, const HtmlAssets& a, const std::optional<Polygon>& mask) {
  const json& d = r.at("dsm");
  std::vector<std::vector<Eigen::Vector2d>> outlines;
  if (mask) outlines = polygon_rings(*mask);
  std::string maps = "<div class=\"maps\">\n";
  if (!a.ortho.empty() && fs::exists(a.ortho) && !a.dsm.empty() && fs::exists(a.dsm)) {
    std::vector<Mark> marks;
    if (r.at("scene").contains("targets_m"))
      for (const auto& t : r.at("scene").at("targets_m"))
        marks.push_back({{t.at("enu_m").at(0).get<double>(), t.at("enu_m").at(1).get<double>()}, t.at("id").get<std::string>()});
    maps += image_map(a.ortho, read_geotiff(a.dsm).transform, marks, 0.75, 480,
                      "orthomosaic (the most nadir view per DSM cell) with the targets' true positions circled");
  }
  if (!a.dsm.empty() && fs::exists(a.dsm)) {
    const Raster dsm = read_geotiff(a.dsm);
    double lo = INFINITY, hi = -INFINITY;
    for (double v : dsm.values)
      if (!std::isnan(v)) lo = std::min(lo, v), hi = std::max(hi, v);
    if (std::isfinite(lo)) maps += raster_map(dsm, Palette::Heights, lo, hi, outlines, 480, "m", "estimated DSM heights");
  }
  if (!a.dsm_error.empty() && fs::exists(a.dsm_error) && d.contains("error")) {
    const double q = std::max(1e-3, d.at("error").at("abs_q95_m").get<double>());
    maps += raster_map(read_geotiff(a.dsm_error), Palette::Diverging, -q, q, outlines, 480, "m",
                       "DSM error (estimate - truth), colour range +- its 95 % quantile of |dz|");
  }
  maps += "</div>\n";
  std::string t = "<table>\n";
  t += row("cell size", num(find(d, "resolution_m")), "m") + row("gridding", xml_escape(d.value("method", "")), "");
  t += row("coverage of the truth DSM's cells", num(find(d, "coverage_fraction")), "fraction");
  if (d.contains("error")) {
    const json& e = d.at("error");
    t += row("cells compared", num(find(e, "cells")), "") + row("mean error", num(find(e, "mean_m")), "m");
    t += row("standard deviation", num(find(e, "sd_m")), "m") + row("RMSE", num(find(e, "rmse_m")), "m");
    t += row("median", num(find(e, "median_m")), "m") + row("NMAD", num(find(e, "nmad_m")), "m");
    t += row("68.3 % / 95 % quantile of |dz|", num(find(e, "abs_q683_m")) + " / " + num(find(e, "abs_q95_m")), "m");
  }
  if (r.contains("doming"))
    for (const auto& [key, label] : {std::pair{"dsm", "doming (DSM error cells)"}, std::pair{"check", "doming (check points)"}})
      if (r.at("doming").contains(key)) {
        const json& g = r.at("doming").at(key);
        t += row(label, fmt::format("{} +- {} over {} m, p = {:.2g}: {}", num(find(g, "dome_height_m")), num(find(g, "dome_height_sigma_m")),
                                    num(find(g, "radius_m")), g.at("p_value").get<double>(),
                                    g.at("significant").get<bool>() ? (g.at("dome_height_m").get<double>() > 0 ? "a dome" : "a bowl") : "none significant"),
                 "m");
      }
  t += "</table>\n<p class=\"note\">Accuracy measures of Hoehle &amp; Hoehle (2009): photogrammetric DSM errors have heavy tails at "
       "walls and breaklines, so the robust median and NMAD describe the bulk and the RMSE the tails.</p>\n";
  std::string hist;
  if (d.contains("error") && d.at("error").contains("histogram"))
    hist = histogram_chart(d.at("error").at("histogram"), "DSM error dz = estimate - truth (m)", "DSM error histogram");
  return section("dsm", "DSM against the truth", maps + hist + t);
}

// The 99.5 % quantile of |values| (a colour range a few outliers do not wash out), at least `floor`.
double abs_quantile(const std::vector<double>& values, double floor) {
  std::vector<double> mag;
  for (double x : values)
    if (!std::isnan(x)) mag.push_back(std::abs(x));
  if (mag.empty()) return floor;
  const auto q = mag.begin() + static_cast<std::ptrdiff_t>(0.995 * static_cast<double>(mag.size() - 1));
  std::nth_element(mag.begin(), q, mag.end());
  return std::max(floor, *q);
}

std::string volume_section(const json& r, const HtmlAssets& a, const std::optional<Polygon>& mask) {
  const json& v = r.at("volume");
  std::string t = "<table>\n<tr><th class=\"l\">volume</th><th>truth (m&sup3;)</th><th>estimate (m&sup3;)</th><th>error (m&sup3;)</th>"
                  "<th>error (%)</th><th>&plusmn; 1&sigma; stated (m&sup3;)</th></tr>\n";
  t += fmt::format("<tr><td class=\"l\">{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n</table>\n",
                   xml_escape(v.value("name", "")), num(find(v, "truth_m3"), 3), num(find(v, "estimate_m3"), 3), num(find(v, "error_m3"), 3),
                   num(find(v, "error_pct"), 3), num(find(v, "sigma_m3"), 3));
  if (v.contains("plane_z_m"))
    t += fmt::format("<p class=\"note\">{}. Estimated from the DSM as the volume below the plane z = {} m net of what lies above it, over {}; "
                     "cut {} m&sup3;, fill {} m&sup3;; {} m&sup2; without data.</p>\n",
                     xml_escape(v.value("definition", "")), num(find(v, "plane_z_m"), 3), xml_escape(v.value("area", "")), num(find(v, "cut_m3"), 3),
                     num(find(v, "fill_m3"), 3), num(find(v, "nodata_area_m2"), 2));
  else
    t += fmt::format("<p class=\"note\">{}. Estimated as the net of the DEM of difference over {}: cut {} m&sup3;, fill {} m&sup3;; "
                     "{} m&sup2; without data.</p>\n",
                     xml_escape(v.value("definition", "")), xml_escape(v.value("area", "")), num(find(v, "cut_m3"), 3), num(find(v, "fill_m3"), 3),
                     num(find(v, "nodata_area_m2"), 2));
  if (v.value("incomplete", false))
    t += fmt::format("<p class=\"note\"><b>Incomplete:</b> {:.1f} % of the area has no data in one DSM or both; change under those holes is "
                     "missing from the estimate and from its stated uncertainty.</p>\n",
                     100.0 * (1.0 - v.value("coverage", 0.0)));
  if (v.contains("uncertainty")) {
    const json& u = v.at("uncertainty");
    const json w = u.value("truth_within_95", json(nullptr));
    t += fmt::format("<p class=\"note\">Stated uncertainty (1&sigma;): systematic {} m&sup3; (a vertical datum sigma of {} m over the area; {}), "
                     "random {} m&sup3;, correlated {} m&sup3; ({}), gap {} m&sup3; ({} m&sup2; bridged by the grid without points). The error is {} &sigma;{}.</p>\n",
                     num(find(u, "systematic_m3"), 3), num(find(u, "systematic_sigma_m"), 4), xml_escape(u.value("systematic_source", "")),
                     num(find(u, "random_m3"), 3), num(find(u, "correlated_m3"), 3), xml_escape(u.value("random_correlated_source", "")),
                     num(find(u, "gap_m3"), 3), num(find(u, "bridged_area_m2"), 1), num(find(u, "error_sigmas"), 2),
                     w.is_boolean() ? (w.get<bool>() ? ": the truth lies inside the stated 95 % interval" : ": the truth lies outside the stated 95 % interval") : "");
    const json sc = u.value("stable_ground_consistency", json(nullptr));
    if (sc.is_object() && !sc.value("holds", true))
      t += fmt::format("<p class=\"note\"><b>Stated uncertainty does not hold:</b> {}.</p>\n", xml_escape(sc.value("statement", "")));
  }
  std::string map;
  if (!a.dod.empty() && fs::exists(a.dod)) {
    const Raster dod = read_geotiff(a.dod);
    // Colour range: the 99.5 % quantile of |dz|, so a few wall cells do not wash the map out.
    const double m = abs_quantile(dod.values, 1e-3);
    std::vector<std::vector<Eigen::Vector2d>> outlines;
    if (mask) outlines = polygon_rings(*mask);
    map = "<div class=\"maps\">" + raster_map(dod, Palette::Diverging, -m, m, outlines, 640, "m", v.contains("plane_z_m") ? "DoD: surface - reference plane, mask outlined" : "DoD: later epoch - first epoch, mask outlined") + "</div>\n";
  }
  return section("volume", "Volume", t + map);
}

// The dense (or imported) cloud's distance to the true surface (report.json dense.surface_error).
std::string surface_rows(const json& d) {
  std::string t;
  if (find(d, "surface_error.georeferenced"))
    t += row("points' distance to the true surface, as georeferenced: median / NMAD / RMSE",
             num(find(d, "surface_error.georeferenced.median_m"), 4) + " / " + num(find(d, "surface_error.georeferenced.nmad_m"), 4) + " / " +
                 num(find(d, "surface_error.georeferenced.rmse_m"), 4),
             "m");
  if (find(d, "surface_error.aligned"))
    t += row("the same after the similarity of the camera centres onto the true ones: RMSE",
             num(find(d, "surface_error.aligned.rmse_m"), 4) + " (" + num(find(d, "surface_error.aligned.rmse_gsd"), 2) + " GSD)", "m");
  if (find(d, "score.at_1gsd")) {
    t += row("benchmark scores at 1 GSD (ETH3D): F-score / accuracy / completeness",
             num(find(d, "score.at_1gsd.f_score"), 3) + " / " + num(find(d, "score.at_1gsd.accuracy"), 3) + " / " + num(find(d, "score.at_1gsd.completeness"), 3), "");
    for (const char* k : {"flat", "slopes", "steep"})
      if (const json* c = find(d, std::string("score.classes.") + k); c && c->value("samples", 0) > 0)
        t += row("&nbsp;&nbsp;" + xml_escape(c->value("name", k)) + ": F-score / accuracy / completeness",
                 num(find(*c, "at_1gsd.f_score"), 3) + " / " + num(find(*c, "at_1gsd.accuracy"), 3) + " / " + num(find(*c, "at_1gsd.completeness"), 3), "");
  }
  return t;
}

std::string reconstruction_section(const json& r) {
  const json& c = r.at("reconstruction");
  std::string t = "<table>\n";
  if (c.value("method", "") == "imported cloud") {  // another tool's cloud: no cameras of its own
    t += row("method", "imported cloud", "") + row("source", xml_escape(c.value("source", "")), "") +
         row("its frame", xml_escape(c.value("source_frame", "")), "") + row("points", num(find(c, "points")), "");
    if (r.contains("dense")) t += surface_rows(r.at("dense"));
    return section("reconstruction", "Reconstruction", t + "</table>\n");
  }
  t += row("method", xml_escape(c.value("method", "")), "") + row("images registered", num(find(c, "registered_images")) + " of " + num(find(c, "images")), "");
  t += row("components", num(find(c, "components")), "") + row("sparse points", num(find(c, "points")), "");
  t += row("reprojection RMSE", num(find(c, "reprojection_rmse_px"), 3), "px");
  t += row("pairs verified / candidates", num(find(c, "pairs.verified")) + " / " + num(find(c, "pairs.candidate")), "");
  if (r.contains("georef")) t += row("georeferencing", xml_escape(r.at("georef").value("method", "")), "");
  if (r.contains("dense")) {
    const json& d = r.at("dense");
    t += row("dense points", num(find(d, "points")), "") + row("images paired for dense matching", num(find(d, "images_paired")), "");
    t += row("dense matching time per image", num(find(d, "seconds_per_image"), 3), "s");
    if (d.contains("coverage"))
      t += row(fmt::format("{} m cells of the scene's extent with dense points", num(find(d, "coverage.cell_m"), 2)), num(find(d, "coverage.fraction"), 4), "") +
           row("holes (regions of empty cells) / the largest", num(find(d, "coverage.hole_regions")) + " / " + num(find(d, "coverage.largest_hole_m2"), 2), "m²");
    t += surface_rows(d);
  }
  t += "</table>\n";
  if (r.contains("epoch_survey")) {
    // A rendered two-epoch study: the later flight's own reconstruction and georeferencing.
    const json& e = r.at("epoch_survey");
    t += fmt::format("<h3>Later epoch ({})</h3>\n<table>\n", xml_escape(e.value("epoch", "")));
    t += row("images registered", num(find(e, "reconstruction.registered_images")) + " of " + num(find(e, "reconstruction.images")), "");
    t += row("reprojection RMSE", num(find(e, "reconstruction.reprojection_rmse_px"), 3), "px");
    t += row("check points RMSE_H / RMSE_V", num(find(e, "check.rmse_h_m")) + " / " + num(find(e, "check.rmse_v_m")), "m");
    if (e.contains("dense")) t += row("dense points", num(find(e, "dense.points")), "") + surface_rows(e.at("dense"));
    t += "</table>\n";
  }
  return section("reconstruction", "Reconstruction", t);
}

std::string cloud_section(const json& r) {
  const json& c = r.at("cloud");
  std::string t = "<table>\n" + row("file", xml_escape(c.value("file", "")), "") + row("points", num(find(c, "points")), "");
  if (c.contains("error")) {
    const json& e = c.at("error");
    t += row("point error RMSE_H", num(find(e, "rmse_h_m")), "m") + row("point error RMSE_V", num(find(e, "rmse_v_m")), "m");
    t += row("mean error (x, y, z)", xml_escape(fmt::format("{:+.4f}, {:+.4f}, {:+.4f}", e["mean_m"][0].get<double>(), e["mean_m"][1].get<double>(),
                                                             e["mean_m"][2].get<double>())),
             "m");
  }
  t += "</table>\n";
  return section("cloud", "Point cloud", t);
}

std::string icp_section(const json& r) {
  const json& c = r.at("icp");
  std::string t = "<table>\n" + row("status", xml_escape(c.value("status", "")), "") + row("iterations", num(find(c, "iterations")), "");
  t += row("inlier RMSE", num(find(c, "inlier_rmse_m")), "m") + row("inlier fraction / overlap", num(find(c, "inlier_fraction"), 3) + " / " + num(find(c, "overlap"), 3), "");
  auto v3 = [](const json& a, int digits) {
    return fmt::format("{:+.{}f}, {:+.{}f}, {:+.{}f}", a[0].get<double>(), digits, a[1].get<double>(), digits, a[2].get<double>(), digits);
  };
  t += row("rotation omega, phi, kappa", v3(c.at("rotation_deg"), 5), "deg") + row("translation", v3(c.at("translation_m"), 4), "m");
  if (c.contains("registration_error_m")) {
    t += row("misregistration before ICP (truth)", v3(c.at("before_m"), 4), "m");
    t += row("misregistration after ICP (truth)", v3(c.at("registration_error_m"), 4), "m");
  }
  t += "</table>\n";
  std::string d;
  for (const auto& it : c.at("log")) d += fmt::format("{} {}\n", it.at("iteration").get<int>(), it.at("rmse_m").get<double>());
  const std::string conv = gnuplot_chart("set logscale y\nset xlabel 'iteration'\nset ylabel 'inlier RMSE (m)'\nset grid\n"
                                         "plot 'log.dat' using 1:2 with linespoints pt 7 ps 0.6 lc rgb '#4a7fb0' notitle",
                                         {{"log.dat", d}}, 620, 320, "ICP convergence");
  const json& h = c.at("residual_histogram");
  std::string hd;
  std::size_t i = 0;
  for (const auto& n : h.at("counts"))
    hd += fmt::format("{} {}\n", h.at("lower_m").get<double>() + (static_cast<double>(i++) + 0.5) * h.at("bin_width_m").get<double>(), n.get<long long>());
  const std::string hist = gnuplot_chart(fmt::format("set style fill solid 0.7\nset boxwidth {}\nset xlabel 'signed residual (m)'\nset ylabel 'pairs'\n"
                                                     "set grid ytics\nplot 'h.dat' using 1:2 with boxes lc rgb '#4a7fb0' notitle",
                                                     h.at("bin_width_m").get<double>()),
                                         {{"h.dat", hd}}, 620, 320, "ICP residual histogram");
  return section("icp", "ICP between the epochs", "<div class=\"maps\">" + conv + hist + "</div>\n" + t);
}

std::string m3c2_section(const json& r, const HtmlAssets& a, const std::optional<Polygon>& mask) {
  const json& m = r.at("m3c2");
  const bool ext = m.contains("external_test");
  auto pct = [](const json* v) { return v && v->is_number() ? fmt::format("{:.1f}", 100 * v->get<double>()) : std::string("&ndash;"); };
  std::string t = "<table>\n<tr><th class=\"l\">test</th><th>false alarms on unchanged ground (%)</th><th>detections of real change (%)</th>"
                  "<th>truth inside the interval (%)</th></tr>\n";
  for (const auto& [label, key] : {std::pair{"internal (LoD95)", "internal"}, std::pair{"external (seed 002)", "external_test"},
                                   std::pair{"with the registration covariance (M3C2-EP)", "ep"}}) {
    if (!m.contains(key)) continue;
    const json& x = m.at(key);
    t += fmt::format("<tr><td class=\"l\">{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n", label, pct(find(x, "false_positive_rate")),
                     pct(find(x, "detection_rate")), pct(find(x, "interval_coverage")));
  }
  t += "</table>\n";
  const json& tr = m.at("truth");
  t += fmt::format("<p class=\"note\">{} core points compared with the truth ({}: {} unchanged, |true distance| &lt; {} m; {} changed by "
                   "&ge; {} m).",
                   num(find(tr, "core_points")), xml_escape(tr.value("definition", "")), num(find(tr, "unchanged")), num(find(tr, "unchanged_below_m"), 2),
                   num(find(tr, "changed")), num(find(tr, "changed_from_m"), 2));
  if (m.contains("error"))
    t += fmt::format(" Distance error: median {} m, NMAD {} m, RMSE {} m.", num(find(m, "error.median_m")), num(find(m, "error.nmad_m")),
                     num(find(m, "error.rmse_m")));
  if (ext)
    t += fmt::format(" External test: F(3, f1 + f2; 1 - alpha) = {}.", num(find(m, "external.f_critical"), 3));
  t += "</p>\n";
  t += "<table>\n<tr><th class=\"l\">edit</th><th class=\"l\">type</th><th>core points</th><th>median distance (m)</th>"
       "<th>median true distance (m)</th><th>significant, internal (%)</th><th>significant, external (%)</th><th>median ratio</th>"
       "<th>|ratio| &ge; 0.7 (%)</th></tr>\n";
  for (const auto& e : m.at("edits"))
    t += fmt::format("<tr><td class=\"l\">{}</td><td class=\"l\">{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
                     xml_escape(e.value("name", "")), xml_escape(e.value("type", "")), num(find(e, "core_points")), num(find(e, "median_distance_m"), 3),
                     num(find(e, "median_true_distance_m"), 3), pct(find(e, "significant_internal")), pct(find(e, "significant_external")),
                     num(find(e, "median_ratio_significant"), 2), pct(find(e, "ratio_at_least_0_7")));
  t += "</table>\n";
  std::vector<std::vector<Eigen::Vector2d>> outlines;
  if (mask) outlines = polygon_rings(*mask);
  std::string maps;
  if (!a.m3c2_distance.empty() && fs::exists(a.m3c2_distance)) {
    const Raster d = read_geotiff(a.m3c2_distance);
    const double lim = abs_quantile(d.values, 1e-3);
    maps += raster_map(d, Palette::Diverging, -lim, lim, outlines, 480, "m", "M3C2 distance (later - first, along the normal)");
    for (const auto& [path, label] : {std::pair{&a.m3c2_internal, "significant by the internal test (LoD95)"},
                                      std::pair{&a.m3c2_external, "significant by the external test (seed 002)"}})
      if (!path->empty() && fs::exists(*path)) maps += raster_map(read_geotiff(*path), Palette::Diverging, -lim, lim, outlines, 480, "m", label);
  }
  if (!a.m3c2_ratio.empty() && fs::exists(a.m3c2_ratio))
    maps += raster_map(read_geotiff(a.m3c2_ratio), Palette::Diverging, -1, 1, outlines, 480, "",
                       std::string("change ratio c_xy / c (seed 002 Eq. 8; sign of the distance) where the ") +
                           (ext ? "external" : "internal") + " test finds change");
  if (!a.m3c2_error.empty() && fs::exists(a.m3c2_error)) {
    const Raster e = read_geotiff(a.m3c2_error);
    const double lim = abs_quantile(e.values, 1e-3);
    maps += raster_map(e, Palette::Diverging, -lim, lim, outlines, 480, "m", "M3C2 distance - true distance");
  }
  return section("m3c2", "M3C2 change between the epochs", t + (maps.empty() ? "" : "<div class=\"maps\">" + maps + "</div>\n"));
}

std::string stages_section(const json& r) {
  std::string t = "<table>\n<tr><th class=\"l\">stage</th><th>seconds</th><th class=\"l\">run</th><th class=\"l\">command (in the study folder)</th></tr>\n";
  std::string d;
  int i = 0;
  for (const auto& s : r.at("stages")) {
    t += fmt::format("<tr><td class=\"l\">{}</td><td>{:.1f}</td><td class=\"l\">{}</td><td class=\"l\"><code>{}</code></td></tr>\n",
                     xml_escape(s.at("stage").get<std::string>()), s.at("seconds").get<double>(), s.at("cached").get<bool>() ? "cached (earlier run)" : "this run",
                     xml_escape(s.at("command").get<std::string>()));
    d += fmt::format("{} {} {}\n", i++, gnuplot_data_string(s.at("stage").get<std::string>()), s.at("seconds").get<double>());
  }
  t += "</table>\n";
  // noenhanced: stage names hold underscores, which gnuplot's enhanced text reads as subscripts.
  const std::string chart = gnuplot_chart("set termoption noenhanced\nset xtics rotate by -30\nset style fill solid 0.7\nset boxwidth 0.6\nset ylabel 'seconds'\nset grid ytics\nset yrange [0:*]\n"
                                          "plot 'stages.dat' using 1:3:xtic(2) with boxes lc rgb '#4a7fb0' notitle",
                                          {{"stages.dat", d}}, 700, 320, "time per stage");
  return section("stages", "Time per stage", chart + t);
}

}  // namespace

const std::vector<Headline>& headlines() {
  static const std::vector<Headline> h{
      {"volume error", "volume.error_pct", "%"},
      {"ICP misregistration left (horizontal)", "icp.registration_error_h_m", "m"},
      {"ICP misregistration left (vertical)", "icp.registration_error_v_m", "m"},
      {"ICP inlier RMSE", "icp.inlier_rmse_m", "m"},
      {"volume estimate", "volume.estimate_m3", "m^3"},
      {"volume truth", "volume.truth_m3", "m^3"},
      {"check points RMSE_H", "check.rmse_h_m", "m"},
      {"check points RMSE_V", "check.rmse_v_m", "m"},
      {"check points RMSE_H", "check.rmse_h_gsd", "GSD"},
      {"check points RMSE_V", "check.rmse_v_gsd", "GSD"},
      {"reprojection RMSE", "reconstruction.reprojection_rmse_px", "px"},
      {"cloud point RMSE_V", "cloud.error.rmse_v_m", "m"},
      {"DSM error NMAD", "dsm.error.nmad_m", "m"},
      {"DSM error RMSE", "dsm.error.rmse_m", "m"},
      {"DSM coverage", "dsm.coverage_fraction", ""},
      {"dense points to the true surface, RMSE (aligned)", "dense.surface_error.aligned.rmse_gsd", "GSD"},
      {"dense coverage of the extent (10 cm cells)", "dense.coverage.fraction", ""},
      {"dense F-score at 1 GSD", "dense.score.at_1gsd.f_score", ""},
      {"dense completeness at 1 GSD, steep faces", "dense.score.classes.steep.at_1gsd.completeness", ""},
      {"GSD", "gsd_m", "m"},
  };
  return h;
}

void check_report_schema(const json& report, const std::string& file) {
  if (!report.is_object() || report.value("schema", "") != "pitlab.report")
    throw InputError({file}, "not a pitlab report (schema 'pitlab.report' expected)");
  const int v = report.value("schema_version", 0);
  if (v > 1) throw InputError({file}, fmt::format("report schema version {} is newer than this pitlab reads (1): use a newer pitlab", v));
  if (v < 1) throw InputError({file}, fmt::format("report schema version {} is not one pitlab ever wrote", v));
}

void write_report_html(const json& r, const HtmlAssets& a, const fs::path& path) {
  std::optional<Polygon> mask;
  if (!a.mask.empty() && fs::exists(a.mask)) mask = read_polygon(a.mask);
  const json& study = r.at("study");
  std::string html = fmt::format("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>pitlab report: {}</title>\n<style>{}</style>\n</head>\n<body>\n",
                                 xml_escape(study.value("name", "")), kReportStyle);
  html += fmt::format("<h1>pitlab report: {}</h1>\n<p class=\"note\">{} simulation of scene <b>{}</b>; frame {}; generated {} by pitlab {} ({}).</p>\n",
                      xml_escape(study.value("name", "")), xml_escape(study.value("simulation", "")), xml_escape(r.at("scene").value("name", "")),
                      xml_escape(r.value("frame", "")), xml_escape(r.value("generated_utc", "")), xml_escape(r.at("versions").value("pitlab", "")),
                      xml_escape(r.at("versions").value("git_revision", "")));
  std::string summary = "<table class=\"headline\">\n";
  for (const auto& h : headlines())
    if (const json* v = find(r, h.metric)) summary += row(h.label, num(v), h.unit);
  summary += "</table>\n";
  html += section("summary", "Summary", summary);
  html += flight_section(r, mask);
  if (r.contains("reconstruction")) html += reconstruction_section(r);
  if (r.contains("targets")) html += targets_section(r);
  html += cloud_section(r);
  html += dsm_section(r, a, mask);
  if (r.contains("icp")) html += icp_section(r);
  if (r.contains("volume")) html += volume_section(r, a, mask);
  if (r.contains("m3c2")) html += m3c2_section(r, a, mask);
  html += stages_section(r);
  json cfg{{"study", study.at("config")}, {"scene", study.at("scene")}, {"flight", study.at("flight")}, {"versions", r.at("versions")}};
  html += section("config", "Configuration, seeds and versions",
                  "<details open><summary>study, scene and flight as run (overrides applied)</summary><pre>" + xml_escape(cfg.dump(2)) + "</pre></details>\n");
  html += "</body>\n</html>\n";
  write_text_atomically(path, html);
}

Comparison compare_reports(const std::vector<json>& reports, const std::vector<std::string>& labels) {
  Comparison c;
  std::vector<const Headline*> rows;
  for (const auto& h : headlines())
    if (std::any_of(reports.begin(), reports.end(), [&](const json& r) { return find(r, h.metric) != nullptr; })) rows.push_back(&h);
  auto value = [](const json* v) { return v && v->is_number() ? fmt::format("{:.4f}", v->get<double>()) : std::string("-"); };
  c.csv = "metric,unit";
  c.html = "<table>\n<tr><th class=\"l\">metric</th><th class=\"l\">unit</th>";
  std::size_t wl = 6, wc = 12;
  for (const Headline* h : rows) wl = std::max(wl, std::string(h->label).size());
  for (const auto& l : labels) wc = std::max(wc, l.size());
  c.text = fmt::format("{:<{}} {:<5}", "metric", wl, "unit");
  for (const auto& l : labels) {
    c.csv += "," + l;
    c.html += "<th>" + xml_escape(l) + "</th>";
    c.text += fmt::format(" {:>{}}", l, wc);
  }
  c.csv += "\n", c.html += "</tr>\n", c.text += "\n";
  for (const Headline* h : rows) {
    c.csv += fmt::format("{} ({}),{}", h->label, h->metric, h->unit);
    c.html += fmt::format("<tr><td class=\"l\">{} <code>{}</code></td><td class=\"l\">{}</td>", h->label, h->metric, h->unit);
    c.text += fmt::format("{:<{}} {:<5}", h->label, wl, h->unit);
    for (const auto& r : reports) {
      const std::string v = value(find(r, h->metric));
      c.csv += "," + v, c.html += "<td>" + v + "</td>", c.text += fmt::format(" {:>{}}", v, wc);
    }
    c.csv += "\n", c.html += "</tr>\n", c.text += "\n";
  }
  c.html = fmt::format("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>pitlab comparison</title>\n<style>{}</style>\n</head>\n"
                       "<body>\n<h1>pitlab comparison</h1>\n<section id=\"comparison\">\n{}</table>\n</section>\n</body>\n</html>\n",
                       kReportStyle, c.html);
  return c;
}

}  // namespace pitlab::reports
