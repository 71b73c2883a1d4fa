#include "pitlab/estimators/records.hpp"

#include <fmt/format.h>
#include <cmath>

namespace pitlab::estimators {

namespace {

using nlohmann::json;

json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// JSON has no infinity: an uncapped distance is null.
json distance(double d) { return std::isfinite(d) ? json(d) : json(nullptr); }

json uncertainty(const VolumeUncertainty& u) {
  return {{"random_m3", u.random_m3}, {"correlated_m3", u.correlated_m3}, {"systematic_m3", u.systematic_m3}, {"gap_m3", u.gap_m3}, {"total_m3", u.total_m3}};
}

}  // namespace

json icp_record(const IcpResult& r, const IcpOptions& o, const Frame& frame) {
  json j;
  j["schema"] = "pitlab.icp";
  j["schema_version"] = 1;
  j["frame"] = frame.to_string();
  j["converged"] = r.converged;
  j["status"] = r.status;
  const Eigen::Matrix4d m = r.ref_from_mov.matrix();
  json rows = json::array();
  for (int i = 0; i < 4; ++i) rows.push_back({m(i, 0), m(i, 1), m(i, 2), m(i, 3)});
  const RigidParameters p = rigid_parameters(r.ref_from_mov);
  j["transform"] = {{"direction", "ref_from_mov: x_ref = s R x_mov + t"},
                    {"matrix", rows},
                    {"scale", r.ref_from_mov.scale},
                    {"rotation_deg", vec(p.rotation_deg)},
                    {"rotation_convention", "R = Rz(kappa) Ry(phi) Rx(omega); [omega, phi, kappa] about x, y, z"},
                    {"translation_m", vec(p.translation_m)}};
  j["uncertainty"] = {{"centre_m", vec(r.centre)},
                      {"sigma_rotation_deg", vec(r.sigma_rotation_deg)},
                      {"sigma_translation_m", vec(r.sigma_translation_m)},
                      {"assumption", r.correlation.modelled ? "spatially correlated residuals (sandwich form with the inlier residuals' variogram)"
                                                            : "independent residuals of the sample: a lower bound for spatially correlated errors"},
                      {"independent", {{"sigma_rotation_deg", vec(r.sigma_rotation_independent_deg)},
                                       {"sigma_translation_m", vec(r.sigma_translation_independent_m)}}}};
  json components = json::array();
  for (const SphericalComponent& k : r.correlation.components) components.push_back({{"sill_m2", k.sill_m2}, {"range_m", k.range_m}});
  j["uncertainty"]["residual_correlation"] = {{"modelled", r.correlation.modelled},
                                              {"note", r.correlation.note},
                                              {"cell_m", r.correlation.cell_m},
                                              {"cells", r.correlation.cells},
                                              {"residual_variance_m2", r.correlation.residual_variance_m2},
                                              {"nugget_m2", r.correlation.nugget_m2},
                                              {"spherical", components},
                                              {"effective_residuals", r.correlation.effective_residuals}};
  json cov = json::array();
  for (int i = 0; i < 6; ++i) {
    json row = json::array();
    for (int k = 0; k < 6; ++k) row.push_back(r.covariance(i, k));
    cov.push_back(row);
  }
  j["uncertainty"]["covariance"] = cov;
  j["uncertainty"]["covariance_order"] = "omega_x, omega_y, omega_z (rad) about centre_m; t_x, t_y, t_z (m)";
  j["iterations"] = r.iterations;
  j["accelerations_rejected"] = r.accelerations_rejected;
  j["time_s"] = r.seconds;
  j["moving_sample"] = r.moving_sample;
  j["stable_points"] = r.stable_points;
  j["stable_ground"] = o.stable_area || o.stable_mask ? (o.stable_mask ? "a raster's cells > 0" : "a polygon") : "all";
  j["reference_sample"] = r.reference_sample;
  j["inlier_rmse_m"] = r.inlier_rmse_m;
  j["inlier_fraction"] = r.inlier_fraction;
  j["overlap"] = r.overlap;
  j["residual_histogram"] = {{"lower_m", r.residuals.lower}, {"bin_width_m", r.residuals.bin_width}, {"counts", r.residuals.counts},
                             {"note", "signed residuals of all pairs at the result; the end bins hold the tails"}};
  json log = json::array();
  for (const auto& it : r.log)
    log.push_back({{"iteration", it.iteration}, {"stage", it.stage}, {"max_distance_m", distance(it.max_distance_m)}, {"points", it.points}, {"pairs", it.pairs},
                   {"inliers", it.inliers}, {"overlap", it.overlap}, {"rmse_m", it.rmse_m},
                   {"step_translation_m", it.step_translation_m}, {"step_rotation_deg", it.step_rotation_deg}, {"accelerated", it.accelerated}});
  j["log"] = log;
  json caps = json::array();
  for (double d : o.max_distance_m) caps.push_back(d);
  j["options"] = {{"metric", to_string(o.metric)},
                  {"overlap", o.overlap},
                  {"min_overlap", o.min_overlap},
                  {"max_distance_m", caps},
                  {"max_iterations", o.max_iterations},
                  {"anderson_memory", o.anderson_memory},
                  {"gross_phase", o.gross_phase},
                  {"tolerance_translation_m", o.tolerance_translation_m},
                  {"tolerance_rotation_deg", o.tolerance_rotation_deg},
                  {"estimate_scale", o.estimate_scale},
                  {"stable_area", o.stable_area.has_value()},
                  {"sample_fraction", o.sample_fraction},
                  {"min_sample", o.min_sample},
                  {"max_sample", o.max_sample},
                  {"reference_ratio", o.reference_ratio},
                  {"coarse_sample", o.coarse_sample},
                  {"voxel_m", o.voxel_m},
                  {"normal_neighbours", o.normal_neighbours},
                  {"correlated_covariance", o.correlated_covariance},
                  {"correlation_cells", o.correlation_cells},
                  {"correlation_ranges", o.correlation_ranges},
                  {"seed", o.seed}};
  return j;
}

json variogram_model_record(const VariogramModel& m) {
  json c = json::array();
  for (const auto& k : m.components) c.push_back({{"sill_m2", k.sill_m2}, {"range_m", k.range_m}});
  return {{"model", "nugget + spherical components (Hugonnet et al. 2022), fitted to the DoD on stable ground"},
          {"nugget_m2", m.nugget_m2},
          {"components", c},
          {"sill_m2", m.sill_m2()},
          {"rms_misfit_m2", m.rms_misfit_m2}};
}

json empirical_variogram_record(const EmpiricalVariogram& e) {
  json bins = json::array();
  for (std::size_t b = 0; b < e.lag_m.size(); ++b) bins.push_back({e.lag_m[b], e.gamma_m2[b], e.pairs[b]});
  return {{"cells", e.cells}, {"variance_m2", e.variance_m2}, {"bins", bins}, {"bins_columns", {"lag_m", "gamma_m2", "pairs"}}};
}

json volume_record(const VolumeResult& v, const VolumeOptions& o, const Frame& frame) {
  json j;
  j["schema"] = "pitlab.volume";
  j["schema_version"] = 1;
  j["frame"] = frame.to_string();
  j["sign"] = "dz = after - before; cut = removed (dz < 0), fill = added; net = fill - cut";
  j["cut_m3"] = v.cut_m3;
  j["fill_m3"] = v.fill_m3;
  j["net_m3"] = v.net_m3;
  j["mask_area_m2"] = v.mask_area_m2;
  j["valid_area_m2"] = v.valid_area_m2;
  j["nodata_area_m2"] = v.nodata_area_m2;
  j["bridged_area_m2"] = v.bridged_area_m2;
  j["coverage"] = v.coverage;
  j["min_coverage"] = o.min_coverage;
  j["incomplete"] = v.incomplete;
  j["sigma_net"] = uncertainty(v.sigma);
  j["lod"] = {{"t", v.lod_t},           {"mean_lod_m", v.mean_lod_m}, {"cut_m3", v.lod_cut_m3},
              {"fill_m3", v.lod_fill_m3}, {"net_m3", v.lod_net_m3},   {"area_m2", v.lod_area_m2},
              {"sigma_net", uncertainty(v.lod_sigma)}};
  j["error_model"] = {{"sigma_before_m", o.sigma_before ? json("raster") : json(o.sigma_before_m)},
                      {"sigma_after_m", o.sigma_after ? json("raster") : json(o.sigma_after_m)},
                      {"correlated_sigma_m", o.correlated_sigma_m},
                      {"correlation_range_m", o.correlation_range_m},
                      {"systematic_sigma_m", o.systematic_sigma_m},
                      {"measured", o.dod_error ? variogram_model_record(*o.dod_error) : json(nullptr)},
                      {"random", "per-cell errors independent between cells"},
                      {"correlated", "spherical variogram averaged over the area (Rolstad et al. 2009)"},
                      {"systematic", "a vertical bias common to the whole area; does not average out"},
                      {"bridged", o.bridged_before || o.bridged_after ? json(fmt::format("given for the {} DEM", o.bridged_before && o.bridged_after ? "before and after" : o.bridged_before ? "before" : "after"))
                                                                       : json("not given (no points-per-cell rasters): the gap term is 0 and bridged cells count as measured")},
                      {"gap", "cells a DEM bridged without points: one unknown per hole, (max - min) / sqrt(12) of the heights around it"}};
  j["masked"] = o.mask.has_value();
  return j;
}

}  // namespace pitlab::estimators
