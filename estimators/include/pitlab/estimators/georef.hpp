// Georeferencing a sparse reconstruction with surveyed targets (GCPs), by either of the two methods
// a method study compares:
//   Helmert    (seed 001's method: "free network + Helmert afterwards"): each control target is
//              triangulated from its image observations in the model as it stands, and the
//              7-parameter similarity from those model coordinates onto the surveyed ones
//              (helmert.hpp: weighted by the survey sigmas, Baarda snooping of blunders) moves the
//              whole model: poses and points.
//   GcpBundle  the Helmert result refined by a bundle adjustment in which the control targets are
//              points with their surveyed coordinates as priors (the survey sigmas) and their
//              image observations as reprojection residuals, as Metashape and OpenMVG do (COLMAP
//              cannot): the block may bend towards the GCPs, not only move.
// Check targets never enter either method: they are triangulated from their image observations in
// the final model and compared with their surveyed coordinates afterwards (validation/).
//
// Frames: the surveyed coordinates must be in a local Cartesian frame (pitlab works in local ENU
// with float64; convert WGS84 / UTM / ECEF GCPs first with core/frame.hpp); the result is in it.
// The similarity's small-angle parameters are reported in the chosen EPSG convention.
#pragma once

#include <string>
#include <vector>

#include "pitlab/core/gcp.hpp"
#include "pitlab/estimators/bundle.hpp"
#include "pitlab/estimators/helmert.hpp"
#include "pitlab/estimators/targets.hpp"

namespace pitlab::estimators {

enum class GeorefMethod { Helmert, GcpBundle };
const char* to_string(GeorefMethod m);  // "helmert", "gcp-ba"

struct GeorefOptions {
  GeorefMethod method = GeorefMethod::Helmert;
  bool snoop = true;            // Baarda data snooping of the control points (Helmert step)
  HelmertOptions helmert;
  BundleOptions bundle;         // GcpBundle: fixed_images is ignored (the GCPs hold the gauge)
  // GcpBundle: adjust a second time with the image coordinates weighted by the first adjustment's
  // a-posteriori sigma (bundle.image_sigma_px is the first's weight). Off by default: weighed at
  // 1 px, as Metashape's default tie-point accuracy weighs them, the GNSS and GCP priors keep more
  // say over an image geometry whose errors are not only the residuals' (on the hand-made pool,
  // tests/cli/handmade_test.cpp, the reweighted block sat 1.9 cm high, +1.28 % of the volume,
  // against 0.5 cm, +0.31 %, at 1 px); the datum's covariance is honest for either (bundle.hpp).
  bool reweight_images = false;
  std::vector<CentrePrior> centre_priors;  // GcpBundle: GNSS positions in the GCPs' frame, if any
  int min_views = 2;            // a target is triangulated from at least this many images
};

struct GeorefTarget {
  std::string id;
  GcpRole role = GcpRole::Control;
  Eigen::Vector3d estimated = Eigen::Vector3d::Zero();  // triangulated in the final model, GCP frame
  Eigen::Vector3d surveyed = Eigen::Vector3d::Zero();
  int views = 0;
  double reprojection_rmse_px = 0.0;
  bool used = false;            // control point that the final estimate used (not rejected)
};

struct GeorefResult {
  GeorefMethod method = GeorefMethod::Helmert;
  BundleProblem model;          // poses and points in the GCPs' frame (GcpBundle: as adjusted)
  HelmertResult helmert;        // model -> GCP frame (the Helmert step of both methods)
  std::vector<std::string> rejected;  // control points dropped by snooping
  std::vector<GeorefTarget> targets;  // every surveyed target seen in >= min_views images
  std::vector<std::string> unobserved;  // surveyed targets seen in fewer (not used, not checked)
  // GcpBundle: the adjusted block's datum and its covariance (bundle.hpp datum_covariance over the
  // model's own points), which holds what the GNSS camera priors add to the control's; nullopt for
  // Helmert (its parameters' sigmas are in `helmert`) or where it cannot be computed.
  std::optional<DatumCovariance> datum;
  double image_sigma_px = 0.0;  // GcpBundle: the image sigma the final adjustment weighed with
};

// `model` in its own frame (e.g. a free network from incremental_sfm); `observations` of the
// targets (targets.hpp), image indices as in model.poses. Throws InputError: an observation of an
// id the GCP file lacks (a mis-typed or mis-identified target, naming the ids), fewer than 3 control
// targets seen in min_views images (naming how many and which lack observations), collinear
// control points (helmert.hpp names the condition number), non-positive sigmas.
GeorefResult georeference(const BundleProblem& model, const GcpSet& gcps, const std::vector<TargetObservation>& observations,
                          const GeorefOptions& options = {});

// A point from its observations in posed images: the linear multi-view DLT (Hartley & Zisserman
// 12.2) refined by a bundle adjustment of the point alone (poses fixed). With 3 or more
// observations, of the largest set within 3 px of the point some pair of them triangulates (a
// RANSAC over all pairs), so that a wrong measurement is left out. nullopt when fewer than 2
// observations or the point ends up behind a camera.
std::optional<Eigen::Vector3d> triangulate_views(const Camera& camera, const std::vector<Pose>& poses,
                                                 const std::vector<Observation2D>& observations);

}  // namespace pitlab::estimators
