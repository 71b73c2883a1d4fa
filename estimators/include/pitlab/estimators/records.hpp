// JSON records of the point-cloud estimators' results, as written by the CLI (icp.json,
// volume.json) and read by reports: every number with its unit in its key, the frame named.
#pragma once

#include <nlohmann/json.hpp>

#include "pitlab/estimators/dem.hpp"
#include "pitlab/estimators/icp.hpp"
#include "pitlab/estimators/volume.hpp"

namespace pitlab::estimators {

// Schema "pitlab.icp" version 1: converged, status, transform (4x4 row-major matrix ref_from_mov,
// six parameters), inlier statistics, covariance, residual histogram, per-iteration log, options.
nlohmann::json icp_record(const IcpResult& r, const IcpOptions& o, const Frame& frame);

// Schema "pitlab.volume" version 1: cut, fill, net, areas, uncertainty parts, LoD-thresholded
// volumes, the options' sigmas and assumptions.
nlohmann::json volume_record(const VolumeResult& v, const VolumeOptions& o, const Frame& frame);

// A fitted variogram (nugget, components, misfit) and the empirical one it was fitted to (bins
// of lag, semivariance and pairs), as volume.json's error_model.measured and stable_ground hold them.
nlohmann::json variogram_model_record(const VariogramModel& m);
nlohmann::json empirical_variogram_record(const EmpiricalVariogram& e);

}  // namespace pitlab::estimators
