// Spatially correlated error of a DEM (or a DEM of difference) measured on stable ground, and
// the error of its mean over an area.
//
// A DoD's values on ground that did not change are its errors. Their empirical semivariogram
//   gamma(h) = 1 / (2 N(h)) sum over the N(h) cell pairs at lag h of (z_i - z_j)^2
// (Matheron 1962) is fitted by a nugget (independent per-cell error) plus one or two spherical
// components of sill s_k and range a_k,
//   gamma(h) = n + sum_k s_k Sph(h / a_k),  Sph(q) = 1.5 q - 0.5 q^3 for q < 1, 1 beyond,
// as xDEM does for DEM errors with several correlation ranges (Hugonnet et al. 2022, IEEE JSTARS
// 15, "Uncertainty analysis of digital elevation models by spatial inference from stable
// terrain"). The variance of the mean error over an area A (taken as a disc of radius
// L = sqrt(A / pi), Rolstad, Haug & Denby 2009, J. Glaciol. 55(192), eq. 8-9) is the sum over the
// components of s_k a_k^2 / (5 L^2) for L >= a_k and s_k (1 - L / a_k + L^3 / (5 a_k^3)) below,
// plus n / N for the nugget over the N cells. Units: metres (values), metres (lags), m^2 (sills).
//
// Pairs: every cell of a seeded random subset against every cell within `short_lag_cells` on
// the grid (short lags, where the nugget and the first range are decided), and random pairs of
// cells for the longer lags, binned on logarithmic lags up to `max_lag_m` (default: half the
// diagonal of the cells' bounding box). Not measured: error that depends on slope or texture
// (heteroscedasticity, Hugonnet et al.'s other half); the fit is of the stable cells given.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "pitlab/core/raster.hpp"

namespace pitlab::estimators {

struct EmpiricalVariogram {
  std::vector<double> lag_m;          // mean lag of the pairs in each bin
  std::vector<double> gamma_m2;       // semivariance
  std::vector<std::size_t> pairs;     // pairs in the bin
  std::size_t cells = 0;              // valid cells the pairs were drawn from
  double variance_m2 = 0.0;           // of those cells' values
};

struct VariogramOptions {
  int short_lag_cells = 8;            // exhaustive pairs up to this many cells apart
  std::size_t max_short_cells = 20000;   // cells whose short-lag pairs are taken
  std::size_t long_pairs = 2000000;   // random pairs for the longer lags
  int bins = 30;
  double max_lag_m = 0.0;             // 0: half the diagonal of the cells' bounding box
  int ranges = 2;                     // spherical components fitted: 1 or 2
  std::uint64_t seed = 1;
  std::string problem() const;
};

// The cells with values (finite) and, when `stable` is given, stable > 0 (a weight raster on the
// same grid, e.g. mask_fractions of the stable area) enter. Throws InputError with fewer than
// 100 such cells (a variogram of fewer says nothing of ranges).
EmpiricalVariogram empirical_variogram(const Raster& values, const Raster* stable, const VariogramOptions& options = {});

struct SphericalComponent {
  double sill_m2 = 0.0, range_m = 0.0;
};

struct VariogramModel {
  double nugget_m2 = 0.0;
  std::vector<SphericalComponent> components;  // by increasing range
  double rms_misfit_m2 = 0.0;                  // pair-weighted RMS of model - empirical over the bins
  double gamma(double lag_m) const;
  double sill_m2() const;                      // nugget + the components' sills
};

// Weighted least squares (weights: the bins' pair counts; Ceres, parameters in logs so that they
// stay positive), from several starts, the best kept. A component whose rise within the lags
// measured is under twice the fit's RMS misfit is noise fitted, not a range: it is dropped and
// the rest refitted (two ranges become one; one becomes a nugget alone). A range shorter than the
// shortest lag joins the nugget. So `components` may hold fewer than `ranges`.
VariogramModel fit_variogram(const EmpiricalVariogram& v, int ranges = 2);

// Rolstad et al. 2009's factor for one spherical component of range `range_m` over a disc of area
// `area_m2` (L = sqrt(A / pi)): a^2 / (5 L^2) for L >= a, 1 - L / a + L^3 / (5 a^3) below; the
// variance of the mean is the component's sill times it. 0 for a non-positive area or range.
double disc_variance_factor(double area_m2, double range_m);

// Variance (m^2) of the mean error over an area of `area_m2` covered by `cells` independent
// nugget cells, by the disc approximation above.
double mean_error_variance(const VariogramModel& m, double area_m2, double cells);

// Variance (m^2) of mean_A(e) - mean_B(e) for an error field e of variogram m on the cells of
// `grid` (its geotransform), A and B given as per-cell weights (area fractions; 0 = not in it; the
// same size as grid.values): the error left in a volume after the mean error of stable ground B
// was subtracted from its area A (a DoD's bias correction, Nuth & Kaab 2011), where the two means
// share their long-range error. With d_i = a_i / sum a - b_i / sum b it is
//   n sum_i d_i^2 + sum_k s_k sum_i sum_j d_i d_j rho_k(|x_i - x_j|),  rho_k = 1 - Sph(h / a_k),
// the nugget part exact (shared cells cancel), each spherical part summed over blocks of cells
// (at most ~2,500 blocks, each a quarter of the range or finer) or, for a range under four blocks,
// as sum_i d_i^2 max(1, pi a_k^2 / (5 A_c)) (the covariance's integral, pi a^2 / 5, over each
// cell's neighbours, d nearly constant within a range). Throws InputError for an empty A or B or a
// size that is not the grid's.
struct MeanDifferenceVariance {
  double nugget_m2 = 0.0;      // the independent per-cell part
  double correlated_m2 = 0.0;  // the spherical components' part
};
MeanDifferenceVariance difference_of_means_variance(const VariogramModel& m, const Raster& grid, const std::vector<double>& a,
                                                    const std::vector<double>& b);

}  // namespace pitlab::estimators
