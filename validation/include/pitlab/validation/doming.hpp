// Doming detector: is there a systematic dome (or bowl) in a model's vertical errors?
//
// Parallel nadir flight lines with self-calibrated radial distortion and few GCPs bend a
// photogrammetric surface into a dome: the radial distortion and the surface's curvature are
// nearly interchangeable in that geometry, and the bundle adjustment trades one for the other
// (James & Robson 2014, "Mitigating systematic error in topographic models derived from UAV and
// ground-based image networks", ESPL 39; Wackrow & Chandler 2011). The dome is radially
// symmetric about the block's centre, so the detector fits, to vertical errors e_i (estimate -
// truth, metres) at horizontal positions (x_i, y_i) (any metric frame, e.g. ENU):
//   plane:  e = a + b x + c y
//   dome:   e = a + b x + c y + d r^2,   r^2 = (x - x0)^2 + (y - y0)^2, (x0, y0) the points' centroid
// by least squares (Eigen, QR), and tests d = 0 with the F test of the nested models (one extra
// parameter: F = t^2 of d; Fisher-Snedecor distribution, boost::math), the residual variance
// estimated from the fit. The dome's height is -d R^2: how much higher the centre stands than
// a circle of radius R (the largest r of the points) around it; positive for a dome, negative
// for a bowl.
//
// The test takes the errors as independent. Check-point residuals are; the cells of a DSM error
// raster are not (errors correlate over the matching window and beyond): thin them to about one
// per correlation length first, or the p-value is overconfident (the height is not affected).
#pragma once

#include <Eigen/Core>
#include <vector>

namespace pitlab::validation {

struct DomeSample {
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();  // horizontal position, metres
  double error_m = 0.0;                          // vertical error, estimate - truth, metres
};

struct DomeFit {
  std::size_t n = 0;
  Eigen::Vector2d centre_xy = Eigen::Vector2d::Zero();  // (x0, y0)
  double radius_m = 0.0;                                // R: the largest distance from the centre
  double offset_m = 0.0, tilt_x = 0.0, tilt_y = 0.0;    // a (at the centre), b, c (m per m)
  double curvature_per_m = 0.0;                         // d (1/m)
  double curvature_sigma = 0.0;                         // its standard error
  double dome_height_m = 0.0;                           // -d R^2 (positive: dome, negative: bowl)
  double dome_height_sigma_m = 0.0;
  double rms_plane_m = 0.0, rms_dome_m = 0.0;           // residual RMS of either model
  double f_statistic = 0.0, p_value = 1.0;              // F test of d = 0 (1 and n - 4 degrees of freedom)
  bool significant = false;                             // p_value < alpha
};

// Throws InputError for fewer than 6 samples (the test needs residual degrees of freedom), a
// non-finite value, or points that do not span two dimensions (collinear: no dome can be told
// from a tilt).
DomeFit fit_dome(const std::vector<DomeSample>& samples, double alpha = 0.01);

}  // namespace pitlab::validation
