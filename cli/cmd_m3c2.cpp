// pitlab m3c2 REF COMP -o OUT.ply: M3C2 distances from a reference cloud to a compared cloud
// (estimators/m3c2.hpp), with the internal LoD95 test and, given each epoch's check-point
// accuracy, seed 002's external test and the horizontal-change ratio. Writes OUT (PLY or CSV, one
// row per core point with the scalar fields CloudCompare shows) and a summary OUT.json.
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <numbers>
#include <sstream>

#include "command.hpp"
#include "pitlab/core/atomic_file.hpp"
#include "pitlab/core/cloud_io.hpp"
#include "pitlab/core/config.hpp"
#include "pitlab/core/error.hpp"
#include "pitlab/core/median.hpp"
#include "pitlab/core/version.hpp"
#include "pitlab/estimators/m3c2.hpp"

namespace pitlab::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct M3C2Args {
  std::string ref, comp, out, frame, core = "all", core_file, central = "mean", orient = "up", quantile = "welch";
  std::vector<std::string> external;  // two georef.json files
  std::vector<std::string> registration;  // icp.json / georef.json files whose covariances add
  std::vector<double> check_ref, check_comp;  // rmse_x, rmse_y, rmse_z, count
  estimators::M3C2Options o;
  estimators::ExternalAccuracy ext;
};

// An epoch's check-point accuracy from `pitlab georef`'s georef.json (check_accuracy).
estimators::CheckPointAccuracy check_accuracy_from(const fs::path& file) {
  const json j = read_json(file);
  if (j.value("schema", "") != "pitlab.georef")
    throw InputError({}, fmt::format("{}: not a pitlab georef.json (schema {}); give --check-ref/--check-comp instead", file.string(),
                                     j.value("schema", "missing")));
  if (!j.contains("check_accuracy"))
    throw InputError({}, fmt::format("{}: no check_accuracy (the georeferencing had no check points): the external test needs them", file.string()));
  const json& c = j["check_accuracy"];
  return {c.at("rmse_x_m").get<double>(), c.at("rmse_y_m").get<double>(), c.at("rmse_z_m").get<double>(), c.at("n").get<int>()};
}

// The registration covariance M3C2-EP propagates (estimators/m3c2.hpp), from the records that
// state one: an icp.json's six-parameter covariance about its centre, or a georef.json's datum
// sigmas (the translation block alone). Several add: each epoch's georeferencing is its own.
estimators::RegistrationCovariance registration_from(const std::vector<std::string>& files) {
  estimators::RegistrationCovariance r;
  bool rotation = false;
  for (const std::string& f : files) {
    const json j = read_json(f);
    const std::string schema = j.value("schema", "");
    if (schema == "pitlab.icp" && j.contains("uncertainty") && j["uncertainty"].contains("covariance")) {
      if (rotation) throw InputError({f}, "--registration-covariance: a second icp.json; give one alignment's covariance (the others' datum sigmas add)");
      const json& u = j["uncertainty"];
      for (int i = 0; i < 6; ++i)
        for (int k = 0; k < 6; ++k) r.covariance(i, k) += u.at("covariance").at(i).at(k).get<double>();
      for (int i = 0; i < 3; ++i) r.centre(i) = u.at("centre_m").at(i).get<double>();
      rotation = true;
    } else if (schema == "pitlab.georef" && j.contains("datum_sigma_m")) {
      for (int i = 0; i < 3; ++i) r.covariance(3 + i, 3 + i) += std::pow(j["datum_sigma_m"].at(i).get<double>(), 2);
    } else {
      throw InputError({f}, "--registration-covariance: neither an icp.json with uncertainty.covariance nor a georef.json with datum_sigma_m");
    }
  }
  return r;
}

estimators::CheckPointAccuracy check_accuracy_from(const std::vector<double>& v, const char* option) {
  if (v.size() != 4) throw InputError({}, fmt::format("{}: give RMSE_X,RMSE_Y,RMSE_Z,COUNT (metres, check points), got {} values", option, v.size()));
  if (v[3] != std::floor(v[3]) || v[3] < 1) throw InputError({}, fmt::format("{}: the check-point count must be a whole number >= 1 (got {})", option, v[3]));
  return {v[0], v[1], v[2], static_cast<int>(v[3])};
}

std::vector<Eigen::Vector3d> parse_core(const M3C2Args& a, const PointCloud& ref, const CloudReadOptions& ro) {
  if (!a.core_file.empty()) {
    const PointCloud c = read_cloud(a.core_file, ro);
    if (!(c.frame == ref.frame))
      throw InputError({}, fmt::format("--core-points {}: in {}, the reference in {}", a.core_file, c.frame.to_string(), ref.frame.to_string()));
    return c.positions;
  }
  if (a.core == "all") return estimators::core_points(ref, estimators::CoreLayout::All);
  for (const auto& [prefix, layout] : {std::pair{"subsample:", estimators::CoreLayout::Subsample}, std::pair{"grid:", estimators::CoreLayout::Grid}}) {
    const std::string p = prefix;
    if (a.core.rfind(p, 0) == 0) {
      double s = 0;
      try {
        s = std::stod(a.core.substr(p.size()));
      } catch (const std::exception&) {
        throw InputError({}, fmt::format("--core {}: the spacing is not a number", a.core));
      }
      return estimators::core_points(ref, layout, s);
    }
  }
  throw InputError({}, fmt::format("--core {}: use all, subsample:SPACING_M or grid:SPACING_M", a.core));
}

void parse_orientation(const std::string& text, estimators::M3C2Options& o) {
  if (text == "up") {
    o.orientation = estimators::NormalOrientation::Up;
  } else if (text == "sensor") {
    o.orientation = estimators::NormalOrientation::Sensor;
  } else if (text.rfind("towards:", 0) == 0) {
    o.orientation = estimators::NormalOrientation::TowardsPoint;
    double x = 0, y = 0, z = 0;
    char c1 = 0, c2 = 0;
    std::istringstream in(text.substr(8));
    if (!(in >> x >> c1 >> y >> c2 >> z) || c1 != ',' || c2 != ',' || !in.eof())
      throw InputError({}, fmt::format("--orient {}: give towards:X,Y,Z in the clouds' frame", text));
    o.orientation_point = {x, y, z};
  } else {
    throw InputError({}, fmt::format("--orient {}: use up, sensor or towards:X,Y,Z", text));
  }
}

}  // namespace

Runner add_m3c2(CLI::App& app) {
  auto* sub = app.add_subcommand("m3c2", "M3C2 distances between two epochs' clouds, with level of detection and significance tests");
  auto a = std::make_shared<M3C2Args>();
  sub->add_option("REF", a->ref, "reference (earlier) cloud (.ply .las .csv .xyz)")->required();
  sub->add_option("COMP", a->comp, "compared (later) cloud, in the same frame")->required();
  sub->add_option("-o,--out", a->out, "output cloud of core points (.ply or .csv); the summary goes beside it as .json")->required();
  sub->add_option("--normal-scale", a->o.normal_scales_m, "D: diameter of the normal's neighbourhood, m (several, comma separated: the most planar)")
      ->delimiter(',')
      ->required();
  sub->add_option("--projection-scale", a->o.projection_scale_m, "d: diameter of the projection cylinder, m")
      ->required()
      ->check(CLI::PositiveNumber);
  sub->add_option("--max-depth", a->o.max_depth_m, "half length of the cylinder along the normal, m")->check(CLI::PositiveNumber);
  sub->add_option("--core", a->core, "core points: all, subsample:SPACING_M (one per cube) or grid:SPACING_M (horizontal cells)");
  sub->add_option("--core-points", a->core_file, "core points from a cloud file instead");
  sub->add_option("--central", a->central, "mean (with standard deviation) or median (with IQR / 1.349)")->check(CLI::IsMember({"mean", "median"}));
  sub->add_option("--orient", a->orient, "normal orientation: up, sensor (fields sensor_x/y/z) or towards:X,Y,Z");
  sub->add_option("--registration-error", a->o.registration_error_m, "registration error added to the LoD, m")->check(CLI::NonNegativeNumber);
  sub->add_option("--lod-quantile", a->quantile,
                  "the LoD95's multiplier: welch (Student's t at Welch-Satterthwaite's degrees of freedom: few points per cylinder) or "
                  "normal (1.96, as CloudCompare and py4dgeo)")
      ->check(CLI::IsMember({"welch", "normal"}));
  sub->add_option("--registration-covariance", a->registration,
                  "icp.json (its covariance) and/or georef.json files (their datum sigmas), added: the registration uncertainty propagated into "
                  "each distance as M3C2-EP does (writes lod95_ep_m, significant_ep)");
  sub->add_option("--min-points", a->o.min_cylinder_points, "fewest points per cloud in a cylinder")->check(CLI::Range(2, 1000000));
  sub->add_option("--external", a->external, "the two epochs' georef.json (reference, compared): check-point RMSEs for the external test")
      ->expected(2);
  sub->add_option("--check-ref", a->check_ref, "reference epoch's check points: RMSE_X,RMSE_Y,RMSE_Z,COUNT (instead of --external)")->delimiter(',');
  sub->add_option("--check-comp", a->check_comp, "compared epoch's check points: RMSE_X,RMSE_Y,RMSE_Z,COUNT")->delimiter(',');
  sub->add_option("--rtk-sigma-xy", a->ext.rtk_sigma_xy_m, "horizontal sigma of the RTK check points, m (seed 002: 0.03)")->check(CLI::NonNegativeNumber);
  sub->add_option("--rtk-sigma-z", a->ext.rtk_sigma_z_m, "vertical sigma of the RTK check points, m (seed 002: 0.05)")->check(CLI::NonNegativeNumber);
  sub->add_option("--alpha", a->ext.alpha, "probability of error of the external test")->check(CLI::Range(1e-6, 0.5));
  sub->add_option("--frame", a->frame, "frame of clouds whose files name none");
  return [a]() {
    CloudReadOptions ro;
    if (!a->frame.empty()) ro.default_frame = frame_option(a->frame, "--frame");
    a->o.central = a->central == "median" ? estimators::CentralValue::Median : estimators::CentralValue::Mean;
    a->o.lod_quantile = a->quantile == "normal" ? estimators::LodQuantile::Normal : estimators::LodQuantile::Welch;
    parse_orientation(a->orient, a->o);
    if (!a->registration.empty()) a->o.registration = registration_from(a->registration);
    if (const std::string p = a->o.problem(); !p.empty()) throw InputError({}, p);
    const bool external = !a->external.empty() || !a->check_ref.empty() || !a->check_comp.empty();
    if (external) {
      if (!a->external.empty() && (!a->check_ref.empty() || !a->check_comp.empty()))
        throw InputError({}, "give either --external REF_GEOREF COMP_GEOREF or --check-ref and --check-comp, not both");
      if (!a->external.empty()) {
        a->ext.reference = check_accuracy_from(a->external[0]);
        a->ext.compared = check_accuracy_from(a->external[1]);
      } else {
        if (a->check_ref.empty() || a->check_comp.empty()) throw InputError({}, "the external test needs both --check-ref and --check-comp");
        a->ext.reference = check_accuracy_from(a->check_ref, "--check-ref");
        a->ext.compared = check_accuracy_from(a->check_comp, "--check-comp");
      }
      if (const std::string p = a->ext.problem(); !p.empty()) throw InputError({}, p);
    }
    const PointCloud ref = read_cloud(a->ref, ro), comp = read_cloud(a->comp, ro);
    const auto core = parse_core(*a, ref, ro);
    fmt::print("m3c2:    {} reference, {} compared points; {} core points; D {} m, d {} m, max depth {} m\n", ref.size(), comp.size(),
               core.size(), fmt::join(a->o.normal_scales_m, "/"), a->o.projection_scale_m, a->o.max_depth_m);
    const auto* ext = external ? &a->ext : nullptr;
    const auto t0 = std::chrono::steady_clock::now();
    const auto results = estimators::m3c2(ref, comp, core, a->o, ext);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const auto s = estimators::summarise(results, ext);

    json j;
    j["schema"] = "pitlab.m3c2";
    j["schema_version"] = 1;
    j["pitlab_version"] = kVersion;
    j["reference"] = a->ref;
    j["compared"] = a->comp;
    j["frame"] = ref.frame.to_string();
    j["options"] = {{"normal_scales_m", a->o.normal_scales_m}, {"projection_scale_m", a->o.projection_scale_m},
                    {"max_depth_m", a->o.max_depth_m}, {"central", a->central}, {"lod_quantile", a->quantile}, {"orientation", a->orient},
                    {"registration_error_m", a->o.registration_error_m}, {"min_cylinder_points", a->o.min_cylinder_points},
                    {"core", a->core_file.empty() ? a->core : a->core_file}};
    j["summary"] = {{"core_points", s.core_points}, {"computed", s.computed}, {"no_normal", s.no_normal},
                    {"few_reference", s.few_reference}, {"few_compared", s.few_compared}, {"significant", s.significant},
                    {"median_distance_m", s.median_distance_m}, {"median_lod95_m", s.median_lod95_m}, {"time_s", seconds}};
    if (ext) {
      j["external"] = {{"reference", {{"rmse_x_m", ext->reference.rmse_x_m}, {"rmse_y_m", ext->reference.rmse_y_m}, {"rmse_z_m", ext->reference.rmse_z_m}, {"count", ext->reference.count}}},
                       {"compared", {{"rmse_x_m", ext->compared.rmse_x_m}, {"rmse_y_m", ext->compared.rmse_y_m}, {"rmse_z_m", ext->compared.rmse_z_m}, {"count", ext->compared.count}}},
                       {"rtk_sigma_xy_m", ext->rtk_sigma_xy_m}, {"rtk_sigma_z_m", ext->rtk_sigma_z_m}, {"alpha", ext->alpha},
                       {"f_critical", s.f_critical}, {"significant", s.significant_external}};
    }
    if (a->o.registration) {
      std::size_t significant = 0;
      std::vector<double> lod;
      for (const auto& r : results)
        if (r.status == estimators::M3C2Status::Ok) significant += r.significant_ep, lod.push_back(r.lod95_ep_m);
      const auto& c = a->o.registration->covariance;
      j["registration"] = {{"files", a->registration},
                           {"sigma_rotation_deg", {std::sqrt(c(0, 0)) * 180 / std::numbers::pi, std::sqrt(c(1, 1)) * 180 / std::numbers::pi, std::sqrt(c(2, 2)) * 180 / std::numbers::pi}},
                           {"sigma_translation_m", {std::sqrt(c(3, 3)), std::sqrt(c(4, 4)), std::sqrt(c(5, 5))}},
                           {"centre_m", {a->o.registration->centre.x(), a->o.registration->centre.y(), a->o.registration->centre.z()}},
                           {"significant", significant},
                           {"median_lod95_ep_m", lod.empty() ? json(nullptr) : json(upper_median(lod))},
                           {"definition", "LoD95_EP = 1.96 sqrt(sigma1^2/n1 + sigma2^2/n2 + a^T C a), a = [(p - centre) x n, n] (M3C2-EP's registration term)"}};
      fmt::print("EP:      median LoD95 with the registration covariance {:.4f} m; significant {}\n", lod.empty() ? 0.0 : upper_median(lod), significant);
    }
    write_cloud(a->out, estimators::m3c2_cloud(core, results, ref.frame, external, a->o.registration.has_value()));
    const fs::path summary = fs::path(a->out).replace_extension(".json");
    write_text_atomically(summary, j.dump(1) + "\n");
    const double pct = s.computed ? 100.0 / static_cast<double>(s.computed) : 0.0;
    fmt::print("result:  {} computed, {} without a normal, {} / {} with too few reference / compared points\n", s.computed, s.no_normal,
               s.few_reference, s.few_compared);
    fmt::print("change:  median distance {:.4f} m, median LoD95 {:.4f} m; significant (internal) {} ({:.1f} %)\n", s.median_distance_m,
               s.median_lod95_m, s.significant, s.significant * pct);
    if (ext)
      fmt::print("external: F(3, {}; {:.2f}) = {:.3f}; significant {} ({:.1f} %)\n", ext->reference.count + ext->compared.count,
                 1 - ext->alpha, s.f_critical, s.significant_external, s.significant_external * pct);
    fmt::print("wrote {} and {}\n", a->out, summary.string());
    return 0;
  };
}

}  // namespace pitlab::cli
