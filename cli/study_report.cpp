// The report stage of a study: reads the stages' files and compares them with the scene's truth
// (docs/studies.md documents report.json, schema pitlab.report v1). The truth comes from the
// scene stage (truth.json, dsm.tif) and the flight's truth/ folder, never from the estimate.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <optional>

#include "pitlab/core/atomic_file.hpp"
#include "pitlab/core/cloud_io.hpp"
#include "pitlab/core/config.hpp"
#include "pitlab/core/error.hpp"
#include "pitlab/core/frame.hpp"
#include "pitlab/core/gcp_io.hpp"
#include "pitlab/core/ply.hpp"
#include "pitlab/core/polygon_io.hpp"
#include "pitlab/core/raster_io.hpp"
#include "pitlab/core/text.hpp"
#include "pitlab/core/version.hpp"
#include "pitlab/estimators/dem.hpp"
#include "pitlab/reports/html.hpp"
#include "pitlab/validation/accuracy.hpp"
#include "study.hpp"

namespace pitlab::cli::study {
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// Accuracy of estimated points against the truth, in the truth's frame (metres).
json accuracy_json(const std::vector<Eigen::Vector3d>& errors, double gsd_m) {
  validation::AccuracyOptions o;
  o.gsd_m = gsd_m;
  const validation::AccuracyReport r = validation::accuracy_of(errors, o);
  return {{"n", r.n},
          {"mean_m", vec({r.x.mean, r.y.mean, r.z.mean})},
          {"rmse_x_m", r.x.rmse},
          {"rmse_y_m", r.y.rmse},
          {"rmse_h_m", r.rmse_h},
          {"rmse_v_m", r.z.rmse},
          {"rmse_3d_m", r.rmse_3d},
          {"rmse_h_gsd", r.rmse_h_per_gsd.value_or(0.0)},
          {"rmse_v_gsd", r.rmse_v_per_gsd.value_or(0.0)},
          {"nssda_h95_m", r.nssda_h95},
          {"nssda_v95_m", r.nssda_v95},
          {"bias_p", vec({r.x.bias_p, r.y.bias_p, r.z.bias_p})}};
}

json dem_stats_json(const validation::DemErrorStats& d) {
  return {{"cells", d.n},       {"mean_m", d.mean},     {"sd_m", d.sd},           {"rmse_m", d.rmse},
          {"min_m", d.min},     {"max_m", d.max},       {"median_m", d.median},   {"nmad_m", d.nmad},
          {"abs_q683_m", d.abs_q683}, {"abs_q95_m", d.abs_q95}};
}

// The check and control points of the georeferencing against the true targets.
json targets_section(const fs::path& out, const Frame& frame, double gsd_m, std::string* csv) {
  const GcpSet truth = read_gcp_csv(out / "flight/truth/targets.csv");
  const GcpSet est = read_gcp_csv(out / "georef/targets_estimated.csv");
  const FrameConverter to_truth(est.frame, truth.frame);
  json points = json::array();
  std::vector<Eigen::Vector3d> check, control;
  *csv = fmt::format("# estimated - true target positions, {} metres\nid,role,true_x_m,true_y_m,true_z_m,dx_m,dy_m,dz_m\n", frame.to_string());
  for (const auto& g : est.points) {
    const Gcp* t = truth.find(g.id);
    if (!t) continue;
    const Eigen::Vector3d e = to_truth(g.position) - t->position;
    (t->role == GcpRole::Check ? check : control).push_back(e);
    points.push_back({{"id", g.id}, {"role", to_string(t->role)}, {"true_m", vec(t->position)}, {"error_m", vec(e)}});
    *csv += fmt::format("{},{},{:.4f},{:.4f},{:.4f},{:.5f},{:.5f},{:.5f}\n", g.id, to_string(t->role), t->position.x(), t->position.y(),
                        t->position.z(), e.x(), e.y(), e.z());
  }
  json j{{"points", points}, {"truth", "flight/truth/targets.csv (the targets' true centres)"}};
  if (!check.empty()) j["check"] = accuracy_json(check, gsd_m);
  if (!control.empty()) j["control"] = accuracy_json(control, gsd_m);
  return j;
}

// Each point's error (position - the true position the ray caster stored in true_x/y/z), or
// nothing for a cloud without them (a reconstruction's).
std::optional<std::vector<Eigen::Vector3d>> point_errors(const PointCloud& c) {
  const auto *x = c.field("true_x"), *y = c.field("true_y"), *z = c.field("true_z");
  if (!x || !y || !z || c.size() == 0) return std::nullopt;
  std::vector<Eigen::Vector3d> e(c.size());
  for (std::size_t i = 0; i < c.size(); ++i) e[i] = c.positions[i] - Eigen::Vector3d(x->values[i], y->values[i], z->values[i]);
  return e;
}

// The number of points of a cloud file: a PLY's header says it without reading the points.
std::size_t point_count(const fs::path& p) {
  if (lower_extension(p) == ".ply")
    if (const PlyElement* v = read_ply_header(p).element("vertex")) return v->count;
  return read_cloud(p).size();
}

// Estimated DSM minus the truth DSM at the estimate's cells (truth sampled bilinearly, exact at
// shared cell centres); cells outside the scene's extent or without data in either are nodata.
Raster dsm_error(const Raster& est, const Raster& truth) {
  Raster err = Raster::filled(est.width, est.height, est.transform, est.frame);
  const bool same_grid = est.width == truth.width && est.height == truth.height && est.transform.origin_x == truth.transform.origin_x &&
                         est.transform.origin_y == truth.transform.origin_y && est.transform.cell_width == truth.transform.cell_width &&
                         est.transform.cell_height == truth.transform.cell_height;
  if (same_grid) {
    for (std::size_t i = 0; i < est.values.size(); ++i) err.values[i] = est.values[i] - truth.values[i];  // NaN where either is
    return err;
  }
  for (int r = 0; r < est.height; ++r)
    for (int c = 0; c < est.width; ++c) {
      const double z = est.at(c, r);
      if (std::isnan(z)) continue;
      const double t = estimators::sample_bilinear(truth, est.transform.cell_center(c, r));
      if (!std::isnan(t)) err.at(c, r) = z - t;
    }
  return err;
}

}  // namespace

json build_report(const Study& s, const fs::path& out, const json& stages) {
  const bool render = s.simulation == Simulation::Render;
  const fs::path dir = out / "report";
  fs::create_directories(dir);
  const json truth = read_json(out / "scene/truth.json");
  const json plan = read_json(out / "flight/plan.json");
  const Frame frame = Frame::parse(truth.at("frame").get<std::string>());
  const double gsd_m = plan.at("rendered_gsd_m").get<double>();

  json j;
  j["schema"] = "pitlab.report";
  j["schema_version"] = 1;
  j["generated_utc"] = utc_now_iso8601();
  j["units"] = "SI with the unit in each key's suffix: _m metres, _m2, _m3, _pct percent, _px pixels, _deg degrees, _s seconds, "
               "_gsd multiples of gsd_m; positions and errors in `frame`; errors are estimate - truth";
  j["frame"] = frame.to_string();
  j["versions"] = {{"pitlab", kVersion}, {"git_revision", kGitRevision}};
  if (fs::exists(out / "flight/flight.json")) {
    const json f = read_json(out / "flight/flight.json");
    if (f.contains("povray")) j["versions"]["povray"] = f["povray"];
  }
  j["study"] = {{"name", s.name},
                {"file", s.file.string()},
                {"simulation", render ? "render" : "raycast"},
                {"seed", s.seed ? json(*s.seed) : json(nullptr)},
                {"config", s.config},
                {"scene", yaml_to_json(YAML::Load(s.scene_yaml))},
                {"flight", yaml_to_json(YAML::Load(s.flight_yaml))}};
  j["gsd_m"] = gsd_m;
  j["scene"] = {{"name", truth.value("scene", "")}, {"kind", truth.value("kind", "")}, {"extent_m", truth.at("extent_enu_m")},
                {"targets", truth.at("targets").size()}};
  json targets_m = json::array();
  for (const auto& t : truth.at("targets")) targets_m.push_back({{"id", t.at("id")}, {"role", t.at("role")}, {"enu_m", t.at("enu_m")}});
  j["scene"]["targets_m"] = targets_m;

  json flight{{"images", plan.at("images")},
              {"lines", plan.at("lines")},
              {"gsd_full_resolution_m", plan.at("gsd_m")},
              {"gsd_m", gsd_m},
              {"forward_overlap", plan.at("forward_overlap")},
              {"side_overlap", plan.at("side_overlap")},
              {"line_spacing_m", plan.at("line_spacing_m")},
              {"length_m", plan.at("length_m")},
              {"duration_s", plan.at("duration_s")},
              {"coverage", plan.at("coverage")}};
  json shots = json::array();
  for (const auto& sh : plan.at("shots")) shots.push_back({{"name", sh.at("name")}, {"centre_m", sh.at("centre_m")}, {"footprint_m", sh.at("footprint_m")}});
  flight["shots"] = shots;
  j["flight"] = flight;

  fs::path cloud_path = out / "flight/raycast.ply";
  if (render) {
    const json rec = read_json(out / "reconstruct/reconstruction.json");
    const json& main = rec.at("components").at(0);
    j["reconstruction"] = {{"method", "pitlab"},
                           {"images", rec.at("images").size()},
                           {"registered_images", main.at("registered")},
                           {"registered_fraction", main.at("registered").get<double>() / static_cast<double>(rec.at("images").size())},
                           {"components", rec.at("components").size()},
                           {"points", main.at("points")},
                           {"reprojection_rmse_px", main.at("reprojection_rmse_px")},
                           {"pairs", rec.at("pairs")},
                           {"times_s", rec.at("times_s")}};
    const json g = read_json(out / "georef/georef.json");
    j["georef"] = {{"method", g.at("method")}, {"helmert", g.at("helmert")}, {"gnss_priors", g.at("gnss_priors")}};
    std::string csv;
    json t = targets_section(out, frame, gsd_m, &csv);
    write_text_atomically(dir / "targets.csv", csv);
    if (t.contains("check")) j["check"] = t["check"];
    if (t.contains("control")) j["control"] = t["control"];
    j["targets"] = t["points"];
    cloud_path = out / "georef/model/sparse.ply";
    if (s.dense.enabled) {
      const json d = read_json(out / "dense/dense.json");
      j["dense"] = {{"method", "semi-global matching of rectified pairs (estimators/dense.hpp)"}, {"points", d.at("points")},
                    {"images_paired", d.at("images_paired")}, {"seconds", d.at("seconds")}, {"seconds_per_image", d.at("seconds_per_image")},
                    {"points_per_second", d.at("points_per_second")}, {"step_px", s.dense.step_px}};
      cloud_path = out / "dense/dense.ply";
    }
  }

  // The cloud the DSM is made from: its size and, for the ray-cast cloud, its point errors.
  const PointCloud cloud = read_cloud(out / "cloud/cloud.ply");
  json c{{"file", "cloud/cloud.ply"}, {"source", fs::relative(cloud_path, out).string()}, {"points", cloud.size()},
         {"source_points", point_count(cloud_path)}};
  const auto errors = point_errors(cloud);
  if (errors) c["error"] = accuracy_json(*errors, gsd_m);
  j["cloud"] = c;

  // DSM error against the truth DSM.
  const Raster est = read_geotiff(out / "dsm/dsm.tif");
  const Raster truth_dsm = read_geotiff(out / "scene/dsm.tif");
  const Raster err = dsm_error(est, truth_dsm);
  write_geotiff(dir / "dsm_error.tif", err);
  std::vector<double> dz;
  for (double v : err.values)
    if (!std::isnan(v)) dz.push_back(v);
  // The truth's cells the estimate could cover: those of the estimate's grid the truth has data at.
  const Raster truth_on_grid = dsm_error(Raster::filled(est.width, est.height, est.transform, est.frame, 0.0), truth_dsm);
  const std::size_t truth_cells = truth_on_grid.valid_count();
  json dsm{{"resolution_m", est.transform.cell_width}, {"method", s.dsm.method}, {"truth", "scene/dsm.tif"},
           {"coverage_fraction", truth_cells ? static_cast<double>(dz.size()) / static_cast<double>(truth_cells) : 0.0}};
  if (!dz.empty()) {
    const validation::DemErrorStats st = validation::dem_error_stats(dz);
    dsm["error"] = dem_stats_json(st);
    // 40 bins over +- twice the 95 % quantile of |dz| (the bulk and the start of the tails);
    // the outer bins also count what lies beyond.
    const double half = std::max(2.0 * st.abs_q95, 1e-3), width = 2.0 * half / 40.0;
    std::vector<long long> counts(40, 0);
    for (double e : dz) ++counts[static_cast<std::size_t>(std::clamp(static_cast<int>(std::floor((e + half) / width)), 0, 39))];
    dsm["error"]["histogram"] = {{"lower_m", -half}, {"bin_width_m", width}, {"counts", counts},
                                 {"note", "the first and last bins include the values beyond them"}};
  }
  j["dsm"] = dsm;

  if (!s.epoch.empty()) {
    // ICP: its own record, and its error against the truth. Each epoch's ray-cast cloud keeps
    // every point's true position, so the misregistration left after ICP is the mean point
    // error of the aligned later epoch minus that of the first (both carry a georeferencing
    // draw, a translation common to the cloud; the noise averages out over the points).
    const json icp = read_json(out / "icp/icp.json");
    auto mean_error = [](const std::optional<std::vector<Eigen::Vector3d>>& e) -> std::optional<Eigen::Vector3d> {
      if (!e) return std::nullopt;
      Eigen::Vector3d m = Eigen::Vector3d::Zero();
      for (const auto& v : *e) m += v;
      return m / static_cast<double>(e->size());
    };
    j["icp"] = {{"converged", icp.at("converged")}, {"status", icp.at("status")}, {"iterations", icp.at("iterations")},
                {"inlier_rmse_m", icp.at("inlier_rmse_m")}, {"inlier_fraction", icp.at("inlier_fraction")}, {"overlap", icp.at("overlap")},
                {"rotation_deg", icp.at("transform").at("rotation_deg")}, {"translation_m", icp.at("transform").at("translation_m")},
                {"sigma_rotation_deg", icp.at("uncertainty").at("sigma_rotation_deg")},
                {"sigma_translation_m", icp.at("uncertainty").at("sigma_translation_m")}, {"time_s", icp.at("time_s")},
                {"log", icp.at("log")}, {"residual_histogram", icp.at("residual_histogram")}};
    const auto e1 = mean_error(errors), e2 = mean_error(point_errors(read_cloud(out / "icp/aligned.ply")));
    if (e1 && e2) {
      const Eigen::Vector3d d = *e2 - *e1;
      j["icp"]["registration_error_m"] = vec(d);
      j["icp"]["registration_error_h_m"] = d.head<2>().norm();
      j["icp"]["registration_error_v_m"] = std::abs(d.z());
      j["icp"]["before_m"] = vec(*mean_error(point_errors(read_cloud(out / "cloud_epoch/cloud.ply"))) - *e1);
    }
  }

  if (s.volume && !s.epoch.empty()) {
    const json v = read_json(out / "volume/volume.json");
    const json* te = nullptr;
    for (const auto& x : truth.at("epochs"))
      if (x.value("name", "") == s.epoch) te = &x;
    if (!te) throw InputError({(out / "scene/truth.json").string()}, fmt::format("the scene has no epoch '{}'", s.epoch));
    const double t = te->at("net_change_m3").get<double>(), e = v.at("net_m3").get<double>();
    j["volume"] = {{"name", "epoch " + s.epoch + " - first epoch"},
                   {"definition", "net change of the surface (fill - cut) between the first epoch and " + s.epoch +
                                      "; truth: the epoch's edits in closed form (excavated " + fmt::format("{:.1f}", te->at("excavated_m3").get<double>()) +
                                      " m^3, deposited " + fmt::format("{:.1f}", te->at("deposited_m3").get<double>()) + " m^3)"},
                   {"truth_m3", t},
                   {"estimate_m3", e},
                   {"error_m3", e - t},
                   {"error_pct", 100.0 * (e - t) / std::abs(t)},
                   {"abs_error_pct", 100.0 * std::abs(e - t) / std::abs(t)},
                   {"sigma_m3", v.at("sigma_net").value("total_m3", 0.0)},
                   {"truth_excavated_m3", te->at("excavated_m3")},
                   {"truth_deposited_m3", te->at("deposited_m3")},
                   {"area", s.volume->inside_mask ? "the scene's volume mask" : "the DSM's extent"},
                   {"cut_m3", v.at("cut_m3")},
                   {"fill_m3", v.at("fill_m3")},
                   {"valid_area_m2", v.at("valid_area_m2")},
                   {"nodata_area_m2", v.at("nodata_area_m2")}};
  } else if (s.volume) {
    const json v = read_json(out / "volume/volume.json");
    const json* tv = nullptr;
    for (const auto& x : truth.at("volumes"))
      if (x.value("name", "") == s.volume->truth) tv = &x;
    if (!tv) throw InputError({(out / "scene/truth.json").string()}, fmt::format("the scene has no truth volume '{}'", s.volume->truth));
    const double t = tv->at("volume_m3").get<double>();
    // Below the plane, net of what is above it (VolumeSpec): -net of surface - plane.
    const double e = -v.at("net_m3").get<double>();
    const double sigma = v.at("sigma_net").value("total_m3", 0.0);
    j["volume"] = {{"name", s.volume->truth},
                   {"definition", tv->value("definition", "")},
                   {"truth_m3", t},
                   {"estimate_m3", e},
                   {"error_m3", e - t},
                   {"error_pct", 100.0 * (e - t) / t},
                   {"abs_error_pct", 100.0 * std::abs(e - t) / t},
                   {"sigma_m3", sigma},
                   {"plane_z_m", s.volume->plane_z_m},
                   {"area", s.volume->inside_mask ? "the scene's volume mask" : "the DSM's extent"},
                   {"cut_m3", v.at("cut_m3")},
                   {"fill_m3", v.at("fill_m3")},
                   {"valid_area_m2", v.at("valid_area_m2")},
                   {"nodata_area_m2", v.at("nodata_area_m2")}};
  }

  j["stages"] = stages;
  write_text_atomically(dir / "report.json", j.dump(1) + "\n");

  std::string stages_csv = "stage,cached,seconds,command\n";
  for (const auto& st : stages)
    stages_csv += fmt::format("{},{},{:.2f},\"{}\"\n", st.at("stage").get<std::string>(), st.at("cached").get<bool>(), st.at("seconds").get<double>(),
                              st.at("command").get<std::string>());
  write_text_atomically(dir / "stages.csv", stages_csv);

  reports::HtmlAssets a;
  a.dsm = out / "dsm/dsm.tif";
  a.dsm_error = dir / "dsm_error.tif";
  if (s.volume) a.dod = out / "volume/dod.tif";
  a.mask = out / "scene/mask.geojson";
  reports::write_report_html(j, a, dir / "report.html");
  return j;
}

}  // namespace pitlab::cli::study
