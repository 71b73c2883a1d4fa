// DEM of difference (DoD) and volumes with their uncertainty.
//
// A DoD is after - before on a common grid (metres; > 0 = deposition/fill, < 0 = excavation/cut).
// Its volume inside a mask polygon is the sum over cells of dz x cell area x the fraction of the
// cell inside the mask (exact polygon clipping at the boundary cells). The volume of one surface
// against a reference plane (a pool below its deck, a stockpile above its base) is the same sum
// over dem - plane.
//
// Uncertainty (1 sigma), in three parts that add in quadrature, each stating its assumption:
//   random      per-cell errors independent between cells: sigma_V = A_c sqrt(sum sigma_dz,i^2),
//               sigma_dz,i = sqrt(sigma_before,i^2 + sigma_after,i^2). This understates the error
//               of photogrammetric DEMs, whose errors are spatially correlated.
//   correlated  a spatially correlated error of standard deviation correlated_sigma_m and range
//               a = correlation_range_m (spherical variogram) averaged over the area A, taken as a
//               disc of radius L = sqrt(A / pi): sigma_mean^2 = sigma_c^2 a^2 / (5 L^2) for L >= a,
//               sigma_c^2 (1 - L / a + L^3 / (5 a^3)) for L < a (Rolstad, Haug & Denby 2009,
//               J. Glaciol. 55(192); used for DoD volumes by Anderson 2019, ESPL 44).
//   measured    instead of the two above, the DoD's error as measured on stable ground
//               (VolumeOptions::dod_error, variogram.hpp: a nugget and one or two spherical ranges
//               fitted to the DoD's values where nothing changed): random = sqrt(A A_c n) for the
//               nugget n over the area's cells, correlated = A sqrt(sum_k s_k f(L, a_k)) with the
//               disc factor f above per component (Hugonnet et al. 2022; Rolstad et al. 2009).
//               After a bias correction on stable ground inside the area (bias_reference), the
//               variance of the area's mean error minus the stable cells' mean, on the cells
//               themselves (variogram.hpp, difference_of_means_variance) instead of the disc.
//   systematic  a vertical bias common to the whole area (the two epochs' vertical georeferencing
//               difference) does not average out: sigma_V = A sigma_sys.
//   gap         cells a DEM bridged deep inside a hole (a value but no point near: the TIN across
//               a hole) hold an interpolation, not a measurement. Each hole (4-connected such
//               cells) is one unknown: its cells' sigmas (bridged_sigma below) add linearly within it,
//               sigma_hole = sum_i A_i sigma_i, and holes add in quadrature. This is the term
//               for the walls and faces the dense matching lost and the TIN spanned (docs/
//               sweeps.md, issue 26: the rendered quick pool's errors, -3.6 % on average, come from there).
// Cells without data at all (a hole the DEM did not bridge) count for nothing: where change lies under them, the net volume misses it and no sigma above says so. A
// volume whose area is covered less than min_coverage is therefore flagged `incomplete`; the
// default 0.95 is the coverage pitlab's rendered pit study must reach (issue 25) and the share at
// which a hole the size of the pit's cut-back benches changes its net volume by more than the
// 1-1.5 % real surveys reach (docs/studies.md).
// Level of detection (Wheaton et al. 2010, Earth Surf. Process. Landforms 35): a cell's change is
// significant when |dz| > LoD_i = t sigma_dz,i; thresholded volumes count only those cells.
#pragma once

#include <optional>
#include <string>

#include "pitlab/core/polygon.hpp"
#include "pitlab/core/raster.hpp"
#include "pitlab/estimators/variogram.hpp"

namespace pitlab::estimators {

// after - before cell by cell. The grids must coincide, or share resolution and cell edges (as
// DEMs snapped by grid_dem do), in which case the DoD covers their intersection. Frames must be
// equal. Throws InputError otherwise.
Raster dem_difference(const Raster& after, const Raster& before);

// dem - plane_z (the volume below a plane is then the DoD's cut).
Raster minus_plane(const Raster& dem, double plane_z);

// Fraction of each cell inside the polygon (1 inside, 0 outside, the exact clipped area fraction
// on the boundary). The polygon must be valid (Polygon::problem) and in the raster's frame.
Raster mask_fractions(const Raster& grid, const Polygon& mask);

// The cells of `cells` (> 0) whose centres lie farther than `distance_m` from the centre of every
// cell of the grid that is not (<= 0 or NaN), as 1, the rest 0: stable ground kept away from the
// change it borders, where a TIN's ramp across a wall or a face (the pool's first 10 cm outside
// its basin: -26 cm on average) belongs to the change, not to the ground's offset (xDEM and
// Hugonnet et al. 2022 exclude such a buffer too). The grid's own edge is no boundary.
Raster eroded(const Raster& cells, double distance_m);

struct VolumeOptions {
  std::optional<Polygon> mask;  // default: every valid cell
  // Per-cell 1-sigma of each DEM (metres), as constants or as rasters on the DoD's grid.
  double sigma_before_m = 0.0, sigma_after_m = 0.0;
  std::optional<Raster> sigma_before, sigma_after;
  double lod_t = 1.96;  // LoD = t sigma_dz (1.96: 95 % for normal errors); 0 = no thresholded volumes
  double correlated_sigma_m = 0.0, correlation_range_m = 0.0;
  double systematic_sigma_m = 0.0;
  // The DoD's error measured on stable ground: replaces the random and correlated terms (the
  // sigmas above then only set the LoD).
  std::optional<VariogramModel> dod_error;
  // The stable cells (weights > 0, on the DoD's grid) whose median was subtracted from the DoD
  // (a bias correction): with dod_error, the random and correlated terms are then of the area's
  // mean error minus those cells' (difference_of_means_variance, variogram.hpp), which share its
  // long-range error; the systematic term holds only what that offset cannot see.
  std::optional<Raster> bias_reference;
  // Per-cell 1-sigma of the bridged cells of each DEM (bridged_sigma), on the DoD's grid.
  std::optional<Raster> bridged_before, bridged_after;
  double min_coverage = 0.95;  // valid / mask area below this: the result is flagged incomplete

  std::string problem() const;
};

struct VolumeUncertainty {
  double random_m3 = 0.0, correlated_m3 = 0.0, systematic_m3 = 0.0, gap_m3 = 0.0, total_m3 = 0.0;
};

struct VolumeResult {
  // Positive magnitudes: cut = material removed (dz < 0), fill = added (dz > 0); net = fill - cut.
  double cut_m3 = 0.0, fill_m3 = 0.0, net_m3 = 0.0;
  double mask_area_m2 = 0.0;    // of the mask (or of the grid)
  double valid_area_m2 = 0.0;   // inside the mask with data
  double nodata_area_m2 = 0.0;  // inside the mask without data: the volume there is unknown
  double bridged_area_m2 = 0.0; // inside the mask, valid, bridged in either DEM (in the gap term)
  double coverage = 0.0;        // valid_area_m2 / mask_area_m2
  bool incomplete = false;      // coverage < VolumeOptions::min_coverage
  VolumeUncertainty sigma;      // of net_m3 over valid_area_m2
  // LoD-thresholded (cells with |dz| > t sigma_dz,i); all zero when lod_t == 0 or sigma_dz == 0.
  double lod_t = 0.0;
  double lod_cut_m3 = 0.0, lod_fill_m3 = 0.0, lod_net_m3 = 0.0;
  double lod_area_m2 = 0.0;     // area of the significant cells
  double mean_lod_m = 0.0;      // mean t sigma_dz over the valid area
  VolumeUncertainty lod_sigma;  // of lod_net_m3 over lod_area_m2
};

// The height uncertainty (1 sigma, metres) of the cells a DEM bridged deep inside a hole. A cell
// with a value and no point of its own (`counts` == 0, as grid_dem counts them) is inside a hole
// when it lies more than twice the points' spacing (1 / sqrt(points per cell) cells, at least one
// cell) from the nearest measured cell: points sparser than the cells leave gaps of their spacing
// everywhere (37 % of the ray-cast pit's 1 m cells), and interpolating across those is gridding,
// whose error the DEM's other terms hold. Such a cell at distance d (8-neighbour steps) gets
// (max - min) / sqrt(12) of the measured heights within d + 1 cells: the interpolation lies
// somewhere between the heights that bound the hole, and a uniform spread over that range is
// what is known of it (a flat floor bridged: ~0; a wall's foot bridged to its top: the wall's
// height / sqrt(12)). 0 on other cells with a value, NaN without a value or with no measured cell
// anywhere. The grids must coincide.
Raster bridged_sigma(const Raster& dem, const Raster& counts);

// Volumes of a DoD (or of dem - plane). Throws InputError for a mask that is invalid, in another
// frame, or that does not meet the raster's data.
VolumeResult volume(const Raster& dod, const VolumeOptions& options = {});

}  // namespace pitlab::estimators
