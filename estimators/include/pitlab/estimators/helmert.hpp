// Similarity (Helmert / Bursa-Wolf) transformations between two point sets, estimated from >= 3
// point pairs with per-axis sigmas on both sides: dst = s R src + t.
//
// Estimation: Umeyama's closed form with scale (Eigen::umeyama) as the start, refined by
// Gauss-Newton weighted least squares. Errors on both sides enter through the propagated
// covariance of each pair's misclosure, Sigma_i = Sigma_dst + s^2 R Sigma_src R^T (the usual
// linearisation of the Gauss-Helmert model). Parameters are the translation, a rotation increment
// and the scale; their covariance is the inverse normal matrix (the input sigmas taken as known,
// variance factor 1), and the a-posteriori variance factor sigma0^2 = v^T P v / r is reported
// beside it (seed 001 fits its Bursa model "by indirect adjustment" in the same way).
//
// Conventions. The rotation is stored as a full matrix (core/transform.hpp). Its small-angle
// parameters follow one of the two EPSG conventions, named in every output:
//   position vector  (EPSG method 1033): R ~ I + [r]x, i.e. R = [[1, -rz, ry], [rz, 1, -rx], [-ry, rx, 1]]
//   coordinate frame (EPSG method 1032): the same with the signs of rx, ry, rz reversed.
// (IOGP Geomatics Guidance Note 7-2, section 4.3.3.) Angles are given in arc seconds, the scale as
// dS in parts per million: s = 1 + dS 1e-6.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "pitlab/core/transform.hpp"

namespace pitlab::estimators {

enum class RotationConvention { PositionVector, CoordinateFrame };
const char* to_string(RotationConvention c);  // "position vector (EPSG 1033)", ...

// Model: 7 parameters; 4 (shift + rotation about the vertical, for levelled models); 3 (shift).
enum class HelmertModel { Similarity7, ShiftYaw4, Shift3 };

struct PointPair {
  std::string id;
  Eigen::Vector3d src = Eigen::Vector3d::Zero(), dst = Eigen::Vector3d::Zero();
  Eigen::Vector3d src_sigma = Eigen::Vector3d::Zero(), dst_sigma = Eigen::Vector3d::Constant(1.0);  // 1-sigma, metres
};

// The seven EPSG parameters of a transform in a convention: tx, ty, tz (m), rx, ry, rz (arc
// seconds), dS (ppm). The angles are the small-angle (antisymmetric) part of the rotation.
struct HelmertParameters {
  Eigen::Vector3d translation_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d rotation_arcsec = Eigen::Vector3d::Zero();
  double scale_ppm = 0.0;
  RotationConvention convention = RotationConvention::PositionVector;
};
HelmertParameters parameters_of(const Similarity3& t, RotationConvention c);
// The transform the EPSG small-angle formula applies (rotation matrix I + [r]x, not orthonormalised).
Eigen::Vector3d apply_small_angle(const HelmertParameters& p, const Eigen::Vector3d& x);
// The exact transform with the rotation built from the angles (rotation vector), for round trips.
Similarity3 similarity_of(const HelmertParameters& p);

struct HelmertOptions {
  HelmertModel model = HelmertModel::Similarity7;
  RotationConvention convention = RotationConvention::PositionVector;
  int max_iterations = 20;
};

struct PairResidual {
  std::string id;
  Eigen::Vector3d residual_m = Eigen::Vector3d::Zero();  // dst - T(src), in the dst frame
  Eigen::Vector3d normalised = Eigen::Vector3d::Zero();  // Baarda's w per axis: v / sigma_v (sigma of the residual)
  double redundancy = 0.0;                               // sum of the pair's redundancy numbers (0..3)
};

struct HelmertResult {
  HelmertModel model = HelmertModel::Similarity7;
  Similarity3 dst_from_src;
  HelmertParameters parameters;
  // Standard deviations of tx, ty, tz (m), rx, ry, rz (arcsec), dS (ppm); zero for fixed parameters.
  Eigen::Matrix<double, 7, 1> sigmas = Eigen::Matrix<double, 7, 1>::Zero();
  Eigen::Matrix<double, 7, 7> covariance = Eigen::Matrix<double, 7, 7>::Zero();  // same units and order
  double sigma0_squared = 0.0;  // a-posteriori variance factor
  int redundancy = 0;           // observations - unknowns
  // Of the normal matrix with angles and ln s times the points' RMS spread as lengths (so that it
  // is dimensionless): 1 to 10 for points spread in 2 or 3 dimensions, about (spread / offset)^2
  // for points `offset` off a line. Its square root is how many times worse the weakest parameter
  // combination is determined than the best.
  double condition_number = 0.0;
  // That weakest combination: the unit eigenvector of the smallest eigenvalue in the order of
  // `sigmas` (tx, ty, tz, rx, ry, rz, dS; zero for fixed parameters), sign arbitrary.
  Eigen::Matrix<double, 7, 1> weakest_direction = Eigen::Matrix<double, 7, 1>::Zero();
  // The global test of the model (e.g. Teunissen, Testing theory, 2000, ch. 3): under a right
  // model and right input sigmas r sigma0^2 is chi-square with r degrees of freedom; this is the
  // bound it exceeds with 5 % probability (0 without redundancy).
  double sigma0_squared_bound95 = 0.0;
  int iterations = 0;
  std::vector<PairResidual> residuals;
};

// Conditioning thresholds on HelmertResult::condition_number (about (spread / offset)^2 for points
// an RMS `offset` off a line, spread being their RMS distance from the centroid). Above
// kHelmertWarnCondition the weakest combination is determined 100 times worse than the best
// (points about 1 % of their spread off a line: 35 cm for a 100 m line); above
// kHelmertRefuseCondition 100,000 times (about 0.3 mm off a 100 m line, where the rotation about the
// line can be wrong by hundreds of arc seconds) and the estimate is refused.
inline constexpr double kHelmertWarnCondition = 1e4;
inline constexpr double kHelmertRefuseCondition = 1e10;

// Throws InputError when fewer than 3 pairs are given, sigmas are not positive, or the points are
// coincident or collinear (condition number above kHelmertRefuseCondition, naming it).
HelmertResult estimate_helmert(const std::vector<PointPair>& pairs, const HelmertOptions& options = {});

// Doubts about an estimate, one line each, empty when there is none. Geometry: a condition number
// above kHelmertWarnCondition, naming it and the parameters that dominate the weakest combination.
// Model: sigma0^2 above its 95 % bound (the input sigmas are too small, a pair is a blunder, or the
// model lacks parameters, e.g. the scale a 4-parameter model does not have).
std::string helmert_geometry_warning(const HelmertResult& result);
std::string helmert_model_warning(const HelmertResult& result);

// Baarda's data snooping: repeatedly estimates, and while the largest |w| exceeds `critical_w`
// (3.29: a two-sided test at alpha = 0.001, the usual choice) drops that pair, keeping at least
// `min_pairs`. Returns the final estimate and the ids dropped, in order.
struct SnoopingResult {
  HelmertResult estimate;
  std::vector<std::string> rejected;
  std::vector<double> rejected_w;
};
SnoopingResult snoop_blunders(std::vector<PointPair> pairs, const HelmertOptions& options = {}, double critical_w = 3.29,
                              std::size_t min_pairs = 4);

}  // namespace pitlab::estimators
