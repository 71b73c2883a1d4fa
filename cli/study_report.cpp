// The report stage of a study: reads the stages' files and compares them with the scene's truth
// (docs/studies.md documents report.json, schema pitlab.report v1). The truth comes from the
// scene stage (truth.json, dsm.tif) and the flight's truth/ folder, never from the estimate.
#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>

#include "pitlab/core/atomic_file.hpp"
#include "pitlab/core/cloud_io.hpp"
#include "pitlab/core/colmap_io.hpp"
#include "pitlab/core/config.hpp"
#include "pitlab/core/error.hpp"
#include "pitlab/core/frame.hpp"
#include "pitlab/core/gcp_io.hpp"
#include "pitlab/core/median.hpp"
#include "pitlab/core/ply.hpp"
#include "pitlab/core/polygon_io.hpp"
#include "pitlab/core/mesh.hpp"
#include "pitlab/core/polygon.hpp"
#include "pitlab/core/raster_io.hpp"
#include "pitlab/core/ray_caster.hpp"
#include "pitlab/core/text.hpp"
#include "pitlab/core/version.hpp"
#include "pitlab/estimators/dem.hpp"
#include "pitlab/reports/html.hpp"
#include "pitlab/validation/accuracy.hpp"
#include "pitlab/validation/doming.hpp"
#include "pitlab/validation/poses.hpp"
#include "pitlab/validation/dense_score.hpp"
#include "pitlab/validation/surface.hpp"
#include "command.hpp"
#include "study.hpp"

namespace pitlab::cli::study {
namespace fs = std::filesystem;
using json = nlohmann::json;

// The benchmark scores of a dense cloud (validation/dense_score.hpp) after the similarity of its
// cameras onto the true ones: accuracy, completeness and F-score at 0.5, 1, 2 and 5 GSD, overall
// and per slope class of the true surface, completeness counted on the surface samples that at
// least two true camera poses see. Samples about 1 per GSD^2, at most about 2 million over the
// extent (coarser on large scenes: the samples are query points; the cloud's density is what is scored).
json dense_score_json(const std::vector<Eigen::Vector3d>& inside, const Similarity3& T, const Mesh& mesh, const RayCaster& caster,
                      const fs::path& colmap_dir, const fs::path& truth_poses, const Polygon& extent, double gsd_m) {
  const ColmapModel model = read_colmap_text(colmap_dir);
  if (model.cameras.empty()) return nullptr;
  std::vector<Pose> poses;
  for (const auto& p : validation::read_poses(truth_poses)) poses.push_back(p.pose);
  std::vector<Eigen::Vector3d> points(inside.size());
  for (std::size_t i = 0; i < inside.size(); ++i) points[i] = T * inside[i];
  static const double kTauGsd[] = {0.5, 1.0, 2.0, 5.0};
  validation::DenseScoreOptions o;
  for (double t : kTauGsd) o.tau_m.push_back(t * gsd_m);
  o.sample_spacing_m = std::max(gsd_m, std::sqrt(extent.area() / 2e6));
  o.area = extent;
  const validation::DenseScore sc = validation::score_dense(points, mesh, caster, model.cameras.begin()->second, poses, o);
  auto series = [](const std::vector<validation::DenseScoreAt>& at) {
    json a = json::array(), c = json::array(), f = json::array();
    for (const auto& x : at) a.push_back(x.accuracy), c.push_back(x.completeness), f.push_back(x.f_score);
    // tau = 1 GSD by name too, for gates and sweep metrics (dotted paths have no indices).
    return json{{"accuracy", a}, {"completeness", c}, {"f_score", f},
                {"at_1gsd", {{"accuracy", at[1].accuracy}, {"completeness", at[1].completeness}, {"f_score", at[1].f_score}}}};
  };
  json j = series(sc.at);
  j["definition"] = "ETH3D / Tanks and Temples: accuracy = share of points within tau of the true mesh; completeness = share of true-surface "
                    "samples seen by >= 2 true cameras within tau of a point; F = 2 a c / (a + c); after the similarity of the cameras onto the true ones";
  j["tau_gsd"] = kTauGsd, j["tau_m"] = o.tau_m, j["points"] = sc.points, j["samples"] = sc.samples, j["samples_unseen"] = sc.samples_unseen,
  j["sample_spacing_m"] = o.sample_spacing_m;
  static const char* const kKeys[] = {"flat", "slopes", "steep"};
  json classes = json::object();
  for (std::size_t k = 0; k < sc.classes.size() && k < 3; ++k) {
    json c = series(sc.classes[k].at);
    c["name"] = sc.classes[k].name, c["points"] = sc.classes[k].points, c["samples"] = sc.classes[k].samples;
    classes[kKeys[k]] = c;
  }
  j["classes"] = classes;
  return j;
}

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

// A dense cloud inside the scene's extent against the scene's mesh (validation/surface.hpp): as
// georeferenced, and after the similarity of its model's camera centres onto the true ones
// (validation/poses.hpp), which removes the georeferencing error and leaves the reconstruction's
// own (issue 6's measure; the usual alignment of benchmarks that know the true cameras).
// `mesh`: the true surface of the flight's epoch; `truth_poses`: its flight's true poses.
json surface_error_json(const fs::path& cloud_path, const fs::path& model_json, const fs::path& out, double gsd_m, const fs::path& mesh_path,
                        const fs::path& truth_poses, json* score = nullptr) {
  const FramedMesh mesh = read_mesh_ply(mesh_path);
  const RayCaster caster(mesh.mesh);
  const Polygon extent = read_polygon(out / "scene/extent.geojson");
  const PointCloud cloud = read_cloud(cloud_path);
  std::vector<Eigen::Vector3d> inside;
  for (const auto& p : cloud.positions)
    if (extent.contains(p.head<2>())) inside.push_back(p);
  if (inside.size() < 3) return {{"points", inside.size()}};
  auto stats = [&](const Similarity3& T) {
    const validation::DemErrorStats st = validation::dem_error_stats(validation::surface_distances(inside, caster, T));
    json j = dem_stats_json(st);
    j.erase("cells");
    j["rmse_gsd"] = st.rmse / gsd_m, j["nmad_gsd"] = st.nmad / gsd_m;
    return j;
  };
  if (model_json.empty())  // no cameras: as georeferenced only
    return {{"points", inside.size()}, {"unit", "m, signed distance to the scene mesh (+ above / in front of the surface)"},
            {"georeferenced", stats({})}};
  const validation::PoseAccuracy pa = validation::pose_accuracy(validation::read_poses(model_json), validation::read_poses(truth_poses),
                                                                validation::PoseAlignment::Similarity);
  const Similarity3& T = pa.truth_from_estimate;
  json aligned = stats(T);
  aligned["similarity"] = {{"scale", T.scale}, {"translation_m", vec(T.translation)},
                           {"rotation_deg", Eigen::AngleAxisd(T.rotation).angle() * 180.0 / 3.14159265358979323846}};
  json j{{"points", inside.size()}, {"unit", "m, signed distance to the scene mesh (+ above / in front of the surface)"},
         {"georeferenced", stats({})}, {"aligned", aligned},
         {"alignment", "similarity of the model's camera centres onto the true ones"}};
  if (score) *score = dense_score_json(inside, T, mesh.mesh, caster, model_json.parent_path() / "colmap", truth_poses, extent, gsd_m);
  return j;
}

// The check and control points of the georeferencing against the true targets.
json targets_section(const fs::path& flight_dir, const fs::path& georef_dir, const Frame& frame, double gsd_m, std::string* csv) {
  const GcpSet truth = read_gcp_csv(flight_dir / "truth/targets.csv");
  const GcpSet est = read_gcp_csv(georef_dir / "targets_estimated.csv");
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
  json j{{"points", points}, {"truth", (flight_dir.filename() / "truth/targets.csv").string() + " (the targets' true centres)"}};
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

// The rigid transform estimate = T true that fits a ray-cast cloud's points to their true
// positions (least squares, Umeyama 1991 without scale), or nothing without true positions.
std::optional<Eigen::Isometry3d> rigid_error(const PointCloud& c) {
  const auto *x = c.field("true_x"), *y = c.field("true_y"), *z = c.field("true_z");
  if (!x || !y || !z || c.size() < 3) return std::nullopt;
  Eigen::Matrix3Xd src(3, c.size()), dst(3, c.size());
  for (std::size_t i = 0; i < c.size(); ++i) {
    src.col(static_cast<Eigen::Index>(i)) << x->values[i], y->values[i], z->values[i];
    dst.col(static_cast<Eigen::Index>(i)) = c.positions[i];
  }
  return Eigen::Isometry3d(Eigen::umeyama(src, dst, false));
}

// The true surface of the study's later epoch: its mesh file (truth.json `epochs`).
fs::path epoch_mesh(const Study& s, const fs::path& out, const json& truth) {
  for (const auto& x : truth.at("epochs"))
    if (x.value("name", "") == s.epoch) return out / "scene" / x.at("mesh").get<std::string>();
  throw InputError({(out / "scene/truth.json").string()}, fmt::format("the scene has no epoch '{}'", s.epoch));
}

// The volume's stated uncertainty (volume.json, estimators/volume.hpp) beside its actual error:
// whether the truth lies inside the stated 95 % interval (+- 1.96 sigma) is what a Monte Carlo
// sweep counts to check the statement (issue 11's coverage check).
json volume_uncertainty(const json& v, double error_m3, const std::string& systematic_source) {
  const json& sn = v.at("sigma_net");
  const double sigma = sn.value("total_m3", 0.0);
  return {{"sigma_m3", sigma},
          {"random_m3", sn.value("random_m3", 0.0)},
          {"correlated_m3", sn.value("correlated_m3", 0.0)},
          {"systematic_m3", sn.value("systematic_m3", 0.0)},
          {"gap_m3", sn.value("gap_m3", 0.0)},
          {"bridged_area_m2", v.value("bridged_area_m2", 0.0)},
          {"systematic_sigma_m", v.at("error_model").value("systematic_sigma_m", 0.0)},
          {"systematic_source", systematic_source},
          {"random_correlated_source", v.at("error_model").contains("measured") && !v.at("error_model").at("measured").is_null()
                                           ? "measured: the variogram of the DoD on stable ground (volume.json stable_ground)"
                                           : "none measured (no stable ground given: volume.stable)"},
          {"stable_ground_consistency", v.contains("stable_ground") && v.at("stable_ground").contains("consistency")
                                            ? v.at("stable_ground").at("consistency") : json(nullptr)},
          {"error_sigmas", sigma > 0 ? json(error_m3 / sigma) : json(nullptr)},
          {"truth_within_95", sigma > 0 ? json(std::abs(error_m3) <= 1.96 * sigma) : json(nullptr)}};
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

json dome_json(const validation::DomeFit& f) {
  return {{"samples_used", f.n},          {"radius_m", f.radius_m},        {"dome_height_m", f.dome_height_m},
          {"dome_height_sigma_m", f.dome_height_sigma_m}, {"tilt", {f.tilt_x, f.tilt_y}}, {"rms_plane_m", f.rms_plane_m},
          {"rms_dome_m", f.rms_dome_m}, {"f_statistic", f.f_statistic}, {"p_value", f.p_value}, {"significant", f.significant},
          {"test", "F test of the radial term (validation/doming.hpp), alpha 0.01; dome height = centre above the circle of radius R"}};
}

// The doming test on the DSM's error raster, on the ground outside the scene's volume mask (the
// deck around a pool, the ground beyond a pit's crest): inside, the relief itself is radial, and
// its own errors (a basin's floor seen by fewer images) would pass for a dome. The cells are not
// independent (matching windows, interpolation), so they are thinned to a grid of at most 30 x 30
// samples, and cells off the bulk (beyond 5 NMAD of the median: walls, holes' edges) are left out,
// as the test is least squares. Nullopt with fewer than 6 samples.
std::optional<json> dsm_dome(const Raster& err, const validation::DemErrorStats& st, const Polygon& mask) {
  const int stride = std::max(1, static_cast<int>(std::ceil(std::max(err.width, err.height) / 30.0)));
  std::vector<validation::DomeSample> s;
  std::size_t off_bulk = 0;
  for (int r = stride / 2; r < err.height; r += stride)
    for (int c = stride / 2; c < err.width; c += stride) {
      const double e = err.at(c, r);
      const Eigen::Vector2d xy = err.transform.cell_center(c, r);
      if (std::isnan(e) || mask.contains(xy)) continue;
      if (std::abs(e - st.median) > 5 * std::max(st.nmad, 1e-4)) {
        ++off_bulk;
        continue;
      }
      s.push_back({xy, e});
    }
  if (s.size() < 6) return std::nullopt;
  json j = dome_json(validation::fit_dome(s));
  j["samples"] = fmt::format("DSM error cells outside the volume mask, every {} cells ({:.2f} m), {} beyond 5 NMAD of the median left out", stride,
                             stride * err.transform.cell_width, off_bulk);
  return j;
}

// Signed distance along unit n from p to the surface (the nearer hit of the rays along +n and -n,
// within max_m); nullopt where neither ray meets it.
std::optional<double> along_normal(const RayCaster& surface, const Eigen::Vector3d& p, const Eigen::Vector3d& n, double max_m) {
  const auto up = surface.first_hit(p, n), down = surface.first_hit(p, -n);
  const double a = up ? up->distance : std::numeric_limits<double>::infinity(), b = down ? down->distance : std::numeric_limits<double>::infinity();
  if (std::min(a, b) > max_m) return std::nullopt;
  return a <= b ? a : -b;
}

// M3C2 against the truth: each core point's true distance is measured along its estimated normal
// between the two epochs' true surfaces (ray casts on the scene's meshes), so the estimate's error,
// both tests' false alarms on unchanged ground and their detections of real change, and the
// honesty of each test's interval are known. Writes the maps' rasters into `dir`.
json m3c2_report(const Study& s, const fs::path& out, const json& truth, const fs::path& dir) {
  const json m = read_json(out / "m3c2/m3c2.json");
  const PointCloud c = read_cloud(out / "m3c2/m3c2.ply");
  const auto* dist = c.field("distance_m");
  const auto* lod = c.field("lod95_m");
  const auto* sig = c.field("significant");
  const auto* ratio = c.field("c_ratio");
  const auto* status = c.field("status");
  const auto* sig_ext = c.field("significant_external");
  const auto* sigma_cr = c.field("sigma_cr_m");
  const auto* lod_ep = c.field("lod95_ep_m");
  const auto* sig_ep = c.field("significant_ep");
  if (!dist || !lod || !sig || !ratio || !status) throw Error("report: m3c2/m3c2.ply lacks the M3C2 fields");
  const FramedMesh before = read_mesh_ply(out / "scene/mesh.ply"), after = read_mesh_ply(epoch_mesh(s, out, truth));
  const RayCaster r0(before.mesh), r1(after.mesh);
  const double max_depth = s.m3c2->max_depth_m;
  const bool external = sig_ext && m.contains("external");
  // The external test as an interval: |c| above sqrt(3 F) sigma_cr is significant.
  const double f_crit = external ? m.at("external").at("f_critical").get<double>() : 0.0;

  // Unchanged ground: true |distance| below 2 cm; real change: at least 0.5 m (a survey-relevant
  // change: benches are cut back metres, landslides move metres).
  constexpr double kUnchanged_m = 0.02, kChanged_m = 0.5;
  std::vector<double> truth_d(c.size(), std::numeric_limits<double>::quiet_NaN());
  std::vector<double> err;
  std::size_t unchanged = 0, changed = 0, fp_int = 0, fp_ext = 0, det_int = 0, det_ext = 0, in_lod = 0, in_ext = 0, with_truth = 0;
  std::size_t fp_ep = 0, det_ep = 0, in_ep = 0;
  const bool ep = lod_ep && sig_ep;
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (status->values[i] != 0) continue;
    const Eigen::Vector3d n = c.normals[i].cast<double>();
    const auto t0 = along_normal(r0, c.positions[i], n, max_depth), t1 = along_normal(r1, c.positions[i], n, max_depth);
    if (!t0 || !t1) continue;
    const double t = *t1 - *t0, e = dist->values[i] - t;
    truth_d[i] = t;
    err.push_back(e);
    ++with_truth;
    in_lod += std::abs(e) <= lod->values[i];
    const bool si = sig->values[i] != 0, se = external && sig_ext->values[i] != 0;
    if (external) in_ext += std::abs(e) <= std::sqrt(3 * f_crit) * sigma_cr->values[i];
    const bool sp = ep && sig_ep->values[i] != 0;
    if (ep) in_ep += std::abs(e) <= lod_ep->values[i];
    if (std::abs(t) < kUnchanged_m) ++unchanged, fp_int += si, fp_ext += se, fp_ep += sp;
    if (std::abs(t) >= kChanged_m) ++changed, det_int += si, det_ext += se, det_ep += sp;
  }
  auto rate = [](std::size_t k, std::size_t n) -> json { return n ? json(static_cast<double>(k) / static_cast<double>(n)) : json(); };
  json r;
  r["method"] = "M3C2 (Lague et al. 2013) between the two georeferenced epochs, no fine registration (seed 002)";
  r["options"] = m.at("options");
  r["summary"] = m.at("summary");
  if (external) r["external"] = m.at("external");
  r["truth"] = {{"definition", "distance along each core point's estimated normal between the two epochs' true surfaces (scene meshes)"},
                {"core_points", with_truth},
                {"unchanged_below_m", kUnchanged_m},
                {"changed_from_m", kChanged_m},
                {"unchanged", unchanged},
                {"changed", changed}};
  if (!err.empty()) {
    const validation::DemErrorStats st = validation::dem_error_stats(err);
    r["error"] = {{"n", st.n}, {"mean_m", st.mean}, {"sd_m", st.sd}, {"rmse_m", st.rmse}, {"median_m", st.median}, {"nmad_m", st.nmad},
                  {"abs_q95_m", st.abs_q95}};
  }
  r["internal"] = {{"false_positive_rate", rate(fp_int, unchanged)}, {"detection_rate", rate(det_int, changed)},
                   {"interval_coverage", rate(in_lod, with_truth)}};
  if (external)
    r["external_test"] = {{"false_positive_rate", rate(fp_ext, unchanged)}, {"detection_rate", rate(det_ext, changed)},
                          {"interval_coverage", rate(in_ext, with_truth)}};
  if (ep)
    r["ep"] = {{"definition", "LoD95 with the registration covariance in quadrature (M3C2-EP's registration term; m3c2.json registration)"},
               {"false_positive_rate", rate(fp_ep, unchanged)}, {"detection_rate", rate(det_ep, changed)},
               {"interval_coverage", rate(in_ep, with_truth)}};

  // Per edit of the scene up to this epoch: where it acted (a landslide also where it went).
  json edits = json::array();
  for (const auto& ep : truth.at("epochs")) {
    for (const auto& ed : ep.value("edits", json::array())) {
      Polygon from, to;
      for (const auto& q : ed.at("footprint_enu_m")) from.outer.emplace_back(q[0].get<double>(), q[1].get<double>());
      if (from.outer.size() < 3) continue;  // a bench cut acts along faces, not on a footprint
      const Eigen::Vector2d shift(ed.at("displacement_enu_m")[0].get<double>(), ed.at("displacement_enu_m")[1].get<double>());
      for (const auto& q : from.outer) to.outer.push_back(q + shift);
      std::vector<double> d, t, rt;
      std::size_t n = 0, si = 0, se = 0, steep = 0;
      for (std::size_t i = 0; i < c.size(); ++i) {
        const Eigen::Vector2d xy = c.positions[i].head<2>();
        if (status->values[i] != 0 || !(from.contains(xy) || to.contains(xy))) continue;
        ++n;
        d.push_back(dist->values[i]);
        if (!std::isnan(truth_d[i])) t.push_back(truth_d[i]);
        const bool s_i = sig->values[i] != 0, s_e = external && sig_ext->values[i] != 0;
        si += s_i, se += s_e;
        if (external ? s_e : s_i) {
          rt.push_back(ratio->values[i]);
          steep += std::abs(ratio->values[i]) >= 0.7;
        }
      }
      auto median = [](std::vector<double> v) -> json {
        if (v.empty()) return json();
        return upper_median(std::move(v));
      };
      edits.push_back({{"epoch", ep.at("name")}, {"type", ed.at("type")}, {"name", ed.at("name")}, {"core_points", n},
                       {"median_distance_m", median(d)}, {"median_true_distance_m", median(t)},
                       {"significant_internal", rate(si, n)}, {"significant_external", external ? rate(se, n) : json()},
                       {"median_ratio_significant", median(rt)}, {"ratio_at_least_0_7", rate(steep, rt.size())}});
    }
    if (ep.value("name", "") == s.epoch) break;
  }
  r["edits"] = edits;

  // Maps on the core points' grid (core layout grid: one core point per cell, at its centre).
  const double sp = s.m3c2->core_spacing_m;
  Bounds3 b = c.bounds();
  if (!b.empty()) {
    const GeoTransform g{b.min.x() - sp / 2, b.max.y() + sp / 2, sp, -sp};
    const int w = static_cast<int>(std::lround((b.max.x() - b.min.x()) / sp)) + 1, h = static_cast<int>(std::lround((b.max.y() - b.min.y()) / sp)) + 1;
    Raster rd = Raster::filled(w, h, g, c.frame), ri = rd, re = rd, rr = rd, rerr = rd;
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (status->values[i] != 0) continue;
      const Eigen::Vector2d cr = g.col_row(c.positions[i].head<2>());
      const int col = static_cast<int>(std::floor(cr.x())), row = static_cast<int>(std::floor(cr.y()));
      if (col < 0 || row < 0 || col >= w || row >= h) continue;
      rd.at(col, row) = dist->values[i];
      if (sig->values[i] != 0) ri.at(col, row) = dist->values[i];
      if (external && sig_ext->values[i] != 0) re.at(col, row) = dist->values[i];
      // The ratio of noise is noise (sign(c) |n_xy|): mapped where a test finds change.
      if (external ? sig_ext->values[i] != 0 : sig->values[i] != 0) rr.at(col, row) = ratio->values[i];
      rerr.at(col, row) = dist->values[i] - truth_d[i];
    }
    write_geotiff(dir / "m3c2_distance.tif", rd);
    write_geotiff(dir / "m3c2_internal.tif", ri);
    if (external) write_geotiff(dir / "m3c2_external.tif", re);
    write_geotiff(dir / "m3c2_ratio.tif", rr);
    write_geotiff(dir / "m3c2_error.tif", rerr);
  }
  return r;
}

}  // namespace

// The stated Helmert parameters against the true transform from the reconstruction's frame into
// the scene's: the similarity that best maps the reconstructed camera centres onto the true ones
// (validation/poses.hpp; dozens of centres, each far better determined than the few control
// points the Helmert rests on, so it stands for the truth). Each parameter's error over its
// stated sigma, and whether the stated 95 % interval (1.96 sigma) holds the truth; the sweep
// counts how often it does.
json helmert_truth_json(const json& helmert, const fs::path& model_json, const fs::path& truth_poses) {
  const validation::PoseAccuracy pa =
      validation::pose_accuracy(validation::read_poses(model_json), validation::read_poses(truth_poses), validation::PoseAlignment::Similarity);
  // georef.json's exact rotation matrix (row-major): its EPSG angles are only the small-angle
  // part, which a reconstruction in an arbitrary frame turns far beyond.
  const auto t = helmert.at("translation_m").get<std::vector<double>>();
  const auto m = helmert.at("rotation_matrix").get<std::vector<double>>();
  Similarity3 est{helmert.at("scale").get<double>(), Eigen::Matrix3d::Identity(), {t[0], t[1], t[2]}};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) est.rotation(r, c) = m[static_cast<std::size_t>(3 * r + c)];
  const validation::SimilarityError e = validation::similarity_error(est, pa.truth_from_estimate);
  const auto sig = helmert.at("sigmas").get<std::vector<double>>();
  const std::array<double, 7> err{e.translation_m.x(), e.translation_m.y(), e.translation_m.z(), e.rotation_arcsec.x(),
                                  e.rotation_arcsec.y(), e.rotation_arcsec.z(), e.scale_ppm};
  static const std::array<const char*, 7> names{"tx", "ty", "tz", "rx", "ry", "rz", "scale"};
  json ratio = json::object(), inside = json::object();
  int n = 0, k = 0;
  for (std::size_t i = 0; i < 7; ++i) {
    if (!(sig[i] > 0)) continue;  // a parameter the model held fixed
    ratio[names[i]] = err[i] / sig[i];
    inside[names[i]] = std::abs(err[i]) <= 1.96 * sig[i];
    ++n, k += std::abs(err[i]) <= 1.96 * sig[i];
  }
  return {{"definition", "stated Helmert parameters against the similarity from the reconstructed onto the true camera centres; "
                         "rotation error about the frame's axes (position vector sense), scale error ln(s/s_true) in ppm"},
          {"cameras", pa.compared},
          {"error", {{"translation_m", {err[0], err[1], err[2]}}, {"rotation_arcsec", {err[3], err[4], err[5]}}, {"scale_ppm", err[6]}}},
          {"error_sigmas", ratio},
          {"within_95", inside},
          {"parameters_within_95", n > 0 ? json(static_cast<double>(k) / n) : json(nullptr)}};
}

// GCP-BA's stated datum (georef.json `datum`: the 7 x 7 covariance of the block's error similarity
// about its tie points' centroid c, estimators/bundle.hpp datum_covariance) against the block's
// true error: the similarity that best maps the true camera centres onto the adjusted ones
// (validation/poses.hpp, the inverse of truth_from_estimate), written in the datum's parameters,
// omega (the rotation vector), t = E(c) - c (the error at the centroid) and ln s. The cameras move
// with the block, so their similarity is its datum; what each camera has of its own (millimetres
// with dozens of images tied together) averages out of the fit. Checked on the default pool's
// runs: its t_z within 2 mm of the dense cloud's median distance to the true mesh, t_x and t_y
// within 0.5 mm of the targets' mean error (docs/sweeps.md). Per parameter error / sigma and the
// 95 % interval; the joint statement e^T C^-1 e <= chi^2_7(0.95) = 14.067.
json datum_truth_json(const json& datum, const fs::path& georef_json, const fs::path& model_json, const fs::path& truth_poses) {
  const validation::PoseAccuracy pa =
      validation::pose_accuracy(validation::read_poses(model_json), validation::read_poses(truth_poses), validation::PoseAlignment::Similarity);
  const Similarity3 block = pa.truth_from_estimate.inverse();  // true -> adjusted
  const auto c = datum.at("centre_m").get<std::vector<double>>();
  const Eigen::Vector3d centre(c[0], c[1], c[2]);
  const Eigen::AngleAxisd r(block.rotation);
  Eigen::Matrix<double, 7, 1> e;
  e << r.angle() * r.axis(), block * centre - centre, std::log(block.scale);
  const Eigen::Matrix<double, 7, 7> cov = square_matrix(datum.at("covariance"), 7, georef_json, "datum.covariance");
  static const std::array<const char*, 7> names{"rx", "ry", "rz", "tx", "ty", "tz", "scale"};
  json ratio = json::object(), inside = json::object();
  for (int i = 0; i < 7; ++i) {
    const double sigma = std::sqrt(cov(i, i));
    ratio[names[static_cast<std::size_t>(i)]] = e(i) / sigma;
    inside[names[static_cast<std::size_t>(i)]] = std::abs(e(i)) <= 1.96 * sigma;
  }
  const double chi2 = e.dot(cov.ldlt().solve(e));
  constexpr double kArcsec = 206264.80624709636;
  return {{"definition", "GCP-BA's stated datum covariance against the similarity from the true onto the adjusted camera centres, "
                         "in the datum's parameters about its centre: rotation vector (arcsec), error at the centre (m), ln s (ppm)"},
          {"cameras", pa.compared},
          {"error", {{"rotation_arcsec", {kArcsec * e(0), kArcsec * e(1), kArcsec * e(2)}}, {"translation_m", {e(3), e(4), e(5)}}, {"scale_ppm", 1e6 * e(6)}}},
          {"error_sigmas", ratio},
          {"within_95", inside},
          {"chi2", chi2},
          {"joint_within_95", chi2 <= 14.067}};
}

// The photogrammetric part of a rendered study's report for one flight (folder suffix "" or
// "_epoch"): reconstruction, georeferencing, check and control points against the true targets,
// dense cloud. The targets table goes to *targets_csv when given; *cloud_path is the cloud the
// cloud stage cleaned.
json photogrammetry_json(const Study& s, const fs::path& out, const json& truth, const std::string& suffix, const Frame& frame, double gsd_m,
                         std::string* targets_csv, fs::path* cloud_path) {
  json j;
  const json rec = read_json(out / ("reconstruct" + suffix) / "reconstruction.json");
  const json& main = rec.at("components").at(0);
  const std::string method = rec.contains("imported_from") ? rec["imported_from"].value("tool", "?") + " (imported)" : "pitlab";
  j["reconstruction"] = {{"method", method},
                         {"images", rec.at("images").size()},
                         {"registered_images", main.at("registered")},
                         {"registered_fraction", main.at("registered").get<double>() / static_cast<double>(rec.at("images").size())},
                         {"components", rec.at("components").size()},
                         {"points", main.at("points")},
                         {"reprojection_rmse_px", main.at("reprojection_rmse_px")},
                         {"pairs", rec.at("pairs")},
                         {"times_s", rec.at("times_s")}};
  const fs::path geo = out / ("georef" + suffix);
  const json g = read_json(geo / "georef.json");
  j["georef"] = {{"method", g.at("method")}, {"helmert", g.at("helmert")}, {"gnss_priors", g.at("gnss_priors")}};
  for (const char* k : {"datum_sigma_m", "datum_sigma_definition", "control_datum_sigma_m"})
    if (g.contains(k)) j["georef"][k] = g[k];
  // (a georef.json of before the rotation matrix was written has no exact rotation to compare)
  if (g.at("frame") == frame.to_string() && g.at("helmert").contains("rotation_matrix"))
    j["georef"]["helmert_truth"] = helmert_truth_json(g.at("helmert"), out / ("reconstruct" + suffix) / "reconstruction.json",
                                                      out / ("flight" + suffix) / "truth/poses.json");
  if (g.at("frame") == frame.to_string() && g.contains("datum"))
    j["georef"]["datum_truth"] = datum_truth_json(g["datum"], geo / "georef.json", geo / "model/reconstruction.json", out / ("flight" + suffix) / "truth/poses.json");
  std::string csv;
  json t = targets_section(out / ("flight" + suffix), geo, frame, gsd_m, &csv);
  if (targets_csv) *targets_csv = csv;
  if (t.contains("check")) j["check"] = t["check"];
  if (t.contains("control")) j["control"] = t["control"];
  j["targets"] = t["points"];
  const fs::path model = geo / "model";
  *cloud_path = model / "sparse.ply";
  // The true surface the flight saw: the first epoch's mesh, or the later epoch's.
  const fs::path mesh = suffix.empty() ? out / "scene/mesh.ply" : epoch_mesh(s, out, truth);
  const fs::path truth_poses = out / ("flight" + suffix) / "truth/poses.json";
  if (s.dense.imported) {
    j["dense"] = {{"method", "imported with the model (fused.ply), moved by georef with it"}, {"points", point_count(model / "fused.ply")}};
    j["dense"]["surface_error"] = surface_error_json(model / "fused.ply", model / "reconstruction.json", out, gsd_m, mesh, truth_poses);
    *cloud_path = model / "fused.ply";
  } else if (s.dense.enabled) {
    const fs::path dense = out / ("dense" + suffix);
    const json d = read_json(dense / "dense.json");
    j["dense"] = {{"method", "semi-global matching of rectified pairs, multi-view consistent fusion (estimators/dense.hpp)"}, {"points", d.at("points")},
                  {"images_paired", d.at("images_paired")}, {"seconds", d.at("seconds")}, {"seconds_per_image", d.at("seconds_per_image")},
                  {"points_per_second", d.at("points_per_second")}, {"step_px", s.dense.step_px}};
    if (d.contains("coverage")) j["dense"]["coverage"] = d["coverage"];
    json score;
    j["dense"]["surface_error"] = surface_error_json(dense / "dense.ply", model / "reconstruction.json", out, gsd_m, mesh, truth_poses, &score);
    if (!score.is_null()) j["dense"]["score"] = score;
    *cloud_path = dense / "dense.ply";
  }
  return j;
}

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
  if (render && s.reconstruction.method == "cloud") {
    // Another tool's cloud: no cameras or targets of its own to report; its points against the
    // truth as they stand.
    const json imp = read_json(out / "reconstruct/import.json");
    cloud_path = out / "reconstruct/cloud.ply";
    j["reconstruction"] = {{"method", "imported cloud"}, {"source", imp.at("source")}, {"source_frame", imp.at("source_frame")},
                           {"points", imp.at("points")}};
    j["dense"] = {{"method", "imported cloud"}, {"points", imp.at("points")}, {"surface_error", surface_error_json(cloud_path, {}, out, gsd_m, out / "scene/mesh.ply", {})}};
  } else if (render) {
    std::string csv;
    const json sv = photogrammetry_json(s, out, truth, "", frame, gsd_m, &csv, &cloud_path);
    write_text_atomically(dir / "targets.csv", csv);
    for (const auto& [k, v] : sv.items()) j[k] = v;
    if (!s.epoch.empty()) {
      // The later epoch's own survey: its reconstruction, georeferencing and dense cloud.
      fs::path unused;
      j["epoch_survey"] = photogrammetry_json(s, out, truth, "_epoch", frame, gsd_m, nullptr, &unused);
      j["epoch_survey"]["epoch"] = s.epoch;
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
  // The truth's cells the estimate could cover: those of the estimate's grid inside the scene's
  // extent (the area flown and clipped to; a turned pool's grid also holds its bounding box's
  // corners) where the truth has data.
  const Polygon extent = read_polygon(out / "scene/extent.geojson", est.frame);
  const Raster truth_on_grid = dsm_error(Raster::filled(est.width, est.height, est.transform, est.frame, 0.0), truth_dsm);
  std::vector<double> dz;
  std::size_t truth_cells = 0;
  for (int r = 0; r < err.height; ++r)
    for (int c = 0; c < err.width; ++c) {
      if (!extent.contains(err.transform.cell_center(c, r))) continue;
      truth_cells += !std::isnan(truth_on_grid.at(c, r));
      if (!std::isnan(err.at(c, r))) dz.push_back(err.at(c, r));
    }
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
    if (auto d = dsm_dome(err, st, read_polygon(out / "scene/mask.geojson"))) j["doming"]["dsm"] = *d;
  }
  j["dsm"] = dsm;
  if (j.contains("targets")) {
    std::vector<validation::DomeSample> checks;
    for (const auto& t : j["targets"])
      if (t.value("role", "") == "check" && t.contains("error_m") && t["error_m"].is_array())
        checks.push_back({{t["true_m"][0].get<double>(), t["true_m"][1].get<double>()}, t["error_m"][2].get<double>()});
    if (checks.size() >= 6) {
      j["doming"]["check"] = dome_json(validation::fit_dome(checks));
      j["doming"]["check"]["samples"] = "the check points' vertical errors";
    }
  }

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
    const PointCloud aligned = read_cloud(out / "icp/aligned.ply");
    const auto e1 = mean_error(errors), e2 = mean_error(point_errors(aligned));
    if (e1 && e2) {
      const Eigen::Vector3d d = *e2 - *e1;
      j["icp"]["registration_error_m"] = vec(d);
      j["icp"]["registration_error_h_m"] = d.head<2>().norm();
      j["icp"]["registration_error_v_m"] = std::abs(d.z());
      j["icp"]["before_m"] = vec(*mean_error(point_errors(read_cloud(out / "cloud_epoch/cloud.ply"))) - *e1);
    }
    // The six parameters against the truth: the misregistration left, T2 T1^-1 (each epoch's
    // rigid fit onto its true points), as the small correction icp.json's covariance is of
    // (rotation vector, and the displacement of ICP's centre).
    const auto t1 = rigid_error(cloud), t2 = rigid_error(aligned);
    if (t1 && t2) {
      const Eigen::Isometry3d left = *t2 * t1->inverse();
      const Eigen::AngleAxisd aa(left.rotation());
      const Eigen::Vector3d omega = aa.angle() * aa.axis() * 180.0 / std::numbers::pi;
      const auto centre = icp.at("uncertainty").at("centre_m").get<std::vector<double>>();
      const Eigen::Vector3d c(centre[0], centre[1], centre[2]);
      const Eigen::Vector3d shift = left * c - c;
      const auto sr = icp.at("uncertainty").at("sigma_rotation_deg").get<std::vector<double>>();
      const auto st = icp.at("uncertainty").at("sigma_translation_m").get<std::vector<double>>();
      const std::array<double, 6> err{omega.x(), omega.y(), omega.z(), shift.x(), shift.y(), shift.z()}, sig{sr[0], sr[1], sr[2], st[0], st[1], st[2]};
      static const std::array<const char*, 6> names{"rx", "ry", "rz", "tx", "ty", "tz"};
      json ratio = json::object(), inside = json::object();
      for (std::size_t i = 0; i < 6; ++i)
        if (sig[i] > 0) ratio[names[i]] = err[i] / sig[i], inside[names[i]] = std::abs(err[i]) <= 1.96 * sig[i];
      j["icp"]["truth"] = {{"definition", "the misregistration ICP left: each epoch's cloud fitted rigidly onto its true points, T2 T1^-1 as a "
                                          "rotation vector (degrees) and the displacement of ICP's centre (m), against icp.json's sigmas"},
                           {"rotation_deg", {err[0], err[1], err[2]}}, {"translation_m", {err[3], err[4], err[5]}},
                           {"error_sigmas", ratio}, {"within_95", inside}};
    }
  }

  if (s.volume && !s.epoch.empty()) {
    const json v = read_json(out / "volume/volume.json");
    // Epochs are cumulative: the change since the first survey sums every epoch's edits up to
    // this one.
    double t = 0, excavated = 0, deposited = 0;
    bool found = false;
    const json& epochs = truth.at("epochs");
    for (std::size_t k = 1; k < epochs.size() && !found; ++k) {  // epochs[0] is the first survey's
      const json& x = epochs[k];
      t += x.at("net_change_m3").get<double>();
      excavated += x.at("excavated_m3").get<double>();
      deposited += x.at("deposited_m3").get<double>();
      found = x.value("name", "") == s.epoch;
    }
    if (!found) throw InputError({(out / "scene/truth.json").string()}, fmt::format("the scene has no epoch '{}'", s.epoch));
    const double e = v.at("net_m3").get<double>();
    j["volume"] = {{"name", "epoch " + s.epoch + " - first epoch"},
                   {"definition", "net change of the surface (fill - cut) between the first epoch and " + s.epoch +
                                      "; truth: the edits of every epoch up to it in closed form (excavated " + fmt::format("{:.1f}", excavated) +
                                      " m^3, deposited " + fmt::format("{:.1f}", deposited) + " m^3)"},
                   {"truth_m3", t},
                   {"estimate_m3", e},
                   {"error_m3", e - t},
                   {"error_pct", 100.0 * (e - t) / std::abs(t)},
                   {"abs_error_pct", 100.0 * std::abs(e - t) / std::abs(t)},
                   {"sigma_m3", v.at("sigma_net").value("total_m3", 0.0)},
                   {"uncertainty", volume_uncertainty(v, e - t, "the ICP alignment's vertical translation sigma (icp.json), the epochs sharing the first's datum")},
                   {"truth_excavated_m3", excavated},
                   {"truth_deposited_m3", deposited},
                   {"area", s.volume->inside_mask ? "the scene's volume mask" : "the DSM's extent"},
                   {"cut_m3", v.at("cut_m3")},
                   {"fill_m3", v.at("fill_m3")},
                   {"valid_area_m2", v.at("valid_area_m2")},
                   {"nodata_area_m2", v.at("nodata_area_m2")},
                   {"coverage", v.value("coverage", json(nullptr))},
                   {"incomplete", v.value("incomplete", false)}};
  } else if (s.volume) {
    const json v = read_json(out / "volume/volume.json");
    const json* tv = nullptr;
    for (const auto& x : truth.at("volumes"))
      if (x.value("name", "") == s.volume->truth) tv = &x;
    if (!tv) throw InputError({(out / "scene/truth.json").string()}, fmt::format("the scene has no truth volume '{}'", s.volume->truth));
    const double t = tv->at("volume_m3").get<double>();
    // Below the plane, net of what is above it (VolumeSpec): -net of surface - plane; a volume
    // above its plane (a dump's, truth.json side "above"): +net.
    const bool above = tv->value("side", "below") == "above";
    const double e = (above ? 1.0 : -1.0) * v.at("net_m3").get<double>();
    const double sigma = v.at("sigma_net").value("total_m3", 0.0);
    j["volume"] = {{"name", s.volume->truth},
                   {"definition", tv->value("definition", "")},
                   {"truth_m3", t},
                   {"estimate_m3", e},
                   {"error_m3", e - t},
                   {"error_pct", 100.0 * (e - t) / t},
                   {"abs_error_pct", 100.0 * std::abs(e - t) / t},
                   {"sigma_m3", sigma},
                   {"uncertainty", volume_uncertainty(v, e - t, render && s.reconstruction.method == "cloud" ? "none: the imported cloud's georeferencing is not pitlab's"
                                                                                                               : "the georeferencing's datum sigma (georef.json: GCP-BA's covariance of the block's datum, or the control's datum sigma)")},
                   {"plane_z_m", s.volume->plane_z_m},
                   {"area", s.volume->inside_mask ? "the scene's volume mask" : "the DSM's extent"},
                   {"cut_m3", v.at("cut_m3")},
                   {"fill_m3", v.at("fill_m3")},
                   {"valid_area_m2", v.at("valid_area_m2")},
                   {"nodata_area_m2", v.at("nodata_area_m2")},
                   {"coverage", v.value("coverage", json(nullptr))},
                   {"incomplete", v.value("incomplete", false)}};
  }

  if (s.m3c2) j["m3c2"] = m3c2_report(s, out, truth, dir);

  j["stages"] = stages;
  write_text_atomically(dir / "report.json", j.dump(1) + "\n");

  std::string stages_csv = "stage,cached,seconds,command\n";
  for (const auto& st : stages)
    stages_csv += fmt::format("{},{},{:.2f},\"{}\"\n", st.at("stage").get<std::string>(), st.at("cached").get<bool>(), st.at("seconds").get<double>(),
                              st.at("command").get<std::string>());
  write_text_atomically(dir / "stages.csv", stages_csv);

  reports::HtmlAssets a;
  a.dsm = out / "dsm/dsm.tif";
  if (fs::exists(out / "ortho/ortho.tif")) a.ortho = out / "ortho/ortho.tif";
  a.dsm_error = dir / "dsm_error.tif";
  if (s.volume) a.dod = out / "volume/dod.tif";
  a.mask = out / "scene/mask.geojson";
  if (s.m3c2) {
    a.m3c2_distance = dir / "m3c2_distance.tif";
    a.m3c2_internal = dir / "m3c2_internal.tif";
    a.m3c2_external = dir / "m3c2_external.tif";
    a.m3c2_ratio = dir / "m3c2_ratio.tif";
    a.m3c2_error = dir / "m3c2_error.tif";
  }
  reports::write_report_html(j, a, dir / "report.html");
  return j;
}

}  // namespace pitlab::cli::study
