// The accuracy statistics surveyors report, from point errors (estimate - truth) in a local ENU
// frame, metres:
//   per axis: mean error (bias), standard deviation (n - 1), RMSE, min, max;
//   RMSE_H = sqrt(RMSE_x^2 + RMSE_y^2), RMSE_3D = sqrt(RMSE_x^2 + RMSE_y^2 + RMSE_z^2);
//   NSSDA (FGDC-STD-007.3-1998): horizontal accuracy at 95 % = 1.7308 RMSE_H when RMSE_min /
//   RMSE_max >= 0.6, else 2.4477 x (RMSE_x + RMSE_y) / 2; vertical = 1.9600 RMSE_z;
//   ASPRS Positional Accuracy Standards for Digital Geospatial Data, Edition 2 (2023): accuracy
//   classes by RMSE_H and RMSE_V (the 95 % figures are no longer part of the statement), with the
//   check points' own survey error included, RMSE_product = sqrt(RMSE_measured^2 + RMSE_survey^2),
//   and fewer than the standard's minimum of 30 check points disclosed;
//   accuracy relative to the GSD;
//   bias: Student's t = mean / (sd / sqrt(n)) per axis with its two-sided p-value; normality:
//   Jarque-Bera statistic with its chi-square(2) p-value (a large-sample test: weak below ~30 points).
// Control points and check points are never mixed: a GCP fit is not an accuracy.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

namespace pitlab::validation {

struct AxisStats {
  double mean = 0.0, sd = 0.0, rmse = 0.0, min = 0.0, max = 0.0;
  double bias_t = 0.0, bias_p = 1.0;     // Student's t for mean = 0 and its two-sided p-value
  double jarque_bera = 0.0, normal_p = 1.0;
};

struct AccuracyOptions {
  double survey_rmse_h_m = 0.0, survey_rmse_v_m = 0.0;  // of the check points themselves
  std::optional<double> gsd_m;
};

struct AccuracyReport {
  int n = 0;
  AxisStats x, y, z;
  double rmse_h = 0.0, rmse_3d = 0.0;
  double nssda_h95 = 0.0, nssda_v95 = 0.0;
  bool nssda_h_circular = true;         // RMSE_x ~ RMSE_y (the 1.7308 formula applies)
  double asprs_rmse_h = 0.0, asprs_rmse_v = 0.0;  // with the survey error included
  std::optional<double> rmse_h_per_gsd, rmse_v_per_gsd;
  std::string asprs_statement;          // one paragraph, Edition 2 wording
};

// Throws std::invalid_argument for an empty set or non-finite errors.
AccuracyReport accuracy_of(const std::vector<Eigen::Vector3d>& errors, const AccuracyOptions& options = {});

// Accuracy measures of a DEM/DSM from its height errors dz = estimate - truth (metres) at the cells
// both hold, as Hoehle & Hoehle (2009, ISPRS J. 64:398) recommend for photogrammetric DEMs, whose
// errors are not normal (outliers at breaklines, walls and vegetation): the normal-theory mean, sd
// and RMSE beside the robust median, NMAD = 1.4826 x median(|dz - median|) and the 68.3 % and 95 %
// quantiles of |dz|. Quantiles are taken at rank ceil(p n) (the empirical quantile, no
// interpolation). Throws std::invalid_argument for no errors or non-finite ones.
struct DemErrorStats {
  std::size_t n = 0;
  double mean = 0.0, sd = 0.0, rmse = 0.0, min = 0.0, max = 0.0;
  double median = 0.0, nmad = 0.0, abs_q683 = 0.0, abs_q95 = 0.0;
};
DemErrorStats dem_error_stats(std::vector<double> dz);

}  // namespace pitlab::validation
