// Dense matching of oriented images: for each image, the neighbour that best combines overlap and
// intersection geometry (and, with `partners` > 1, the best ones whose bases make more than 60
// degrees with those chosen: the other side along the line, the next line); each pair rectified (cv::stereoRectify, epipolar lines horizontal or, for
// a baseline along the image's y axis, vertical and matched transposed), semi-global matching
// (Hirschmueller 2008, IEEE TPAMI 30(2); OpenCV StereoSGBM with its left-right consistency check,
// uniqueness test and speckle filter), giving one depth map per pair.
//
// Fusion: each image contributes the points it is the reference view of, those whose nearest
// camera centre (horizontally) is its own, so that neighbouring pairs do not stack layers of noise
// on the same ground. A point is kept when at least `min_consistent_views` other depth maps agree
// with it: projected into the other view, its depth there is within `consistency_sigmas` x the
// two pairs' combined depth precision of the depth that view measured, and the two views' normals
// (from their depth maps) are within `max_normal_angle_deg` (the multi-view geometric consistency
// of Goesele et al. 2006, CVPR; Schoenberger et al. 2016, ECCV, fuse the same way). The kept point
// is the precision-weighted mean of the agreeing views' points, each along its own view's ray.
//
// Per point: colour from the reference image, normal (the agreeing views' mean, towards the
// cameras), "sigma_depth_m" = Z^2 / (f B) x sigma_px (the depth precision of the reference pair
// with base B at depth Z, f in pixels; sigma_px the matching precision assumed), "sigma_m" the
// precision of the fused mean (1 / sqrt(sum of 1 / sigma^2) over the agreeing views), "spread_m"
// the agreeing views' sample standard deviation about it (an empirical check of sigma_m), "views"
// (depth maps fused, the reference's included) and "image" (the reference image's index). Units:
// the model's (metres when georeferenced); frame: the poses'.
#pragma once

#include <Eigen/Core>

#include <filesystem>
#include <string>
#include <vector>

#include "pitlab/core/camera.hpp"
#include "pitlab/core/point_cloud.hpp"
#include "pitlab/core/polygon.hpp"
#include "pitlab/core/raster.hpp"
#include "pitlab/core/raster_io.hpp"
#include "pitlab/core/pose.hpp"
#include "pitlab/core/progress.hpp"

namespace pitlab::estimators {

struct DenseImage {
  std::filesystem::path path;
  std::string name;
  Pose pose;
};

// How the depth maps are matched: semi-global matching of rectified pairs (one map per pair), or
// multi-view PatchMatch stereo with slanted planes (one map per image against its sources;
// estimators/src/patchmatch.hpp).
enum class DenseMatcher { Sgm, PatchMatch };

struct DenseOptions {
  DenseMatcher matcher = DenseMatcher::Sgm;
  int pm_sources = 4;              // PatchMatch: source views per image (the best, then those in other directions)
  int pm_iterations = 6;           // PatchMatch: red-black sweeps
  double pm_max_cost = 0.5;        // PatchMatch: 1 - NCC above this gives no depth
  std::filesystem::path cache_dir; // PatchMatch: depth and normal maps kept here by content hash (empty: none)
  // PatchMatch: a plane every pm_stride image pixels in x and y (1 or 2; 2 is a quarter of the
  // matching). Fusion candidates lie every step_px image pixels; one between two planes' pixels
  // (step_px < pm_stride) takes its depth where its own ray meets the plane of the map pixel
  // above and left of it: the plane is the surface the 9 x 9 window matched, not an interpolation.
  int pm_stride = 2;
  // PatchMatch: the grey images smoothed by a Gaussian of this sigma (pixels) before matching;
  // 0: none. For rendered images: POV-Ray's adaptive anti-aliasing leaves a low-contrast surface
  // point-sampled, so its detail finer than a pixel (the pool deck's granite at 4 cm GSD) differs
  // from view to view, noise to the matcher; 0.8 px took the pool's floor NMAD from 8.8 to 3.7 mm
  // and the deck's 9 mm bias against the floor to 2.5 mm. A camera's optics band-limit real
  // images, whose finest grain is signal that smoothing removes (tests/estimators
  // dense_synthetic_test.cpp: NMAD 0.53 to 0.91 GSD), hence off by default.
  double pm_smoothing_px = 0.0;
  // PatchMatch: > 0 weighs each window sample by its grey level's similarity to the centre's
  // (a Gaussian of this sigma, grey levels 0-255) and by its distance (sigma: the window's
  // radius), the bilateral NCC of Schoenberger et al. 2016 (COLMAP's sigma_color 0.2 of a unit
  // range is 51): a window across a depth edge then matches the side its centre lies on, not
  // the stronger texture ("foreground fattening"). 0: plain NCC.
  double pm_bilateral_sigma = 0.0;
  int step_px = 2;                 // one point per step x step reference pixels (density control)
  int block_size = 7;              // SGBM matching block, odd (in upsampled pixels)
  bool nearest_only = true;        // keep a point only in the image nearest to it
  int upsample = 1;                // match at this multiple of the image resolution (sub-pixel locking)
  int uniqueness_pct = 10;         // SGBM uniqueness ratio
  int p1 = 8, p2 = 32;             // SGM smoothness penalties per block pixel (OpenCV's suggested 8 and 32)
  bool all_paths = false;          // SGM along 8 paths (MODE_HH) instead of 5
  int speckle_window = 100;        // SGBM speckle filter: region size (px) and disparity range
  int speckle_range = 2;
  double min_texture_sd = 1.0;     // grey-level standard deviation in the matching block below which a pixel is not matched
  double min_base_to_depth = 0.08; // pair geometry: B / Z at least this (about 4.6 degrees)
  double max_base_to_depth = 0.6;
  double min_overlap = 0.5;        // share of the reference's sparse points the neighbour sees
  int partners = 1;                // depth maps per reference: its best neighbour, then those in other directions
  double matching_sigma_px = 0.3;  // for sigma_depth_m and the consistency test
  int min_consistent_views = 2;    // other depth maps that must agree (0: no fusion, every matched point)
  double consistency_sigmas = 3.0; // depth agreement within this many combined sigmas
  double max_normal_angle_deg = 60.0; // normals within this angle (pixel-scale normals are noisy at edges)
  int normal_window_px = 4;        // depth-map normals from the points this far either side
  int max_free_space_violations = 0;   // drop a point more views saw beyond than this (-1: no test)
  // PatchMatch's maps: also keep a point while fewer views saw beyond it than agree with it
  // (support outweighs violations, as in Merrell et al. 2007's stability-based fusion), so that
  // a face seen by many views is not lost to one view's stray depth.
  bool violations_below_support = true;
  ProgressStyle progress = ProgressStyle::Auto;
  std::string problem() const;     // empty when usable
};

struct DensePair {
  int reference = -1, neighbour = -1;  // image indices; neighbour -1: no pair found
  double base_m = 0.0, depth_m = 0.0, overlap = 0.0;
  int min_disparity = 0, disparities = 0;
  bool vertical = false;               // epipolar lines along the image's y axis
  std::vector<int> sources;            // PatchMatch: the source images (neighbour is the first)
  std::size_t matched = 0, kept = 0;   // pixels with a disparity; fused points kept as the reference's
};

struct DenseResult {
  PointCloud cloud;
  std::vector<DensePair> pairs;  // per image its partners in turn (one entry with neighbour -1 when none)
  double seconds = 0.0;
};

// `sparse` are the model's sparse points (same frame as the poses). Images are read with OpenCV;
// a missing or unreadable image, fewer than two images, or no image with a partner is an
// InputError naming the problem.
DenseResult densify(const Camera& camera, const std::vector<DenseImage>& images, const std::vector<Eigen::Vector3d>& sparse,
                    const DenseOptions& options = {});

// Coverage of an area by a cloud, on a grid of `cell_m` cells aligned to whole multiples of
// cell_m (frame: the cloud's, x and y): the cells whose centre lies inside `area`, those holding
// no point ("holes"), and the holes' connected regions (8-connected). `counts` holds the points
// per cell, NaN outside the area: 0 marks a hole (write it as a GeoTIFF to see where).
struct Coverage {
  double cell_m = 0.1;
  std::size_t cells = 0, covered = 0;
  double fraction = 0.0;        // covered / cells
  std::size_t hole_regions = 0;
  double largest_hole_m2 = 0.0;
  Raster counts;
};
Coverage coverage_of(const PointCloud& cloud, const Polygon& area, double cell_m = 0.1);

// An orthomosaic on the grid of a DSM (frame and units: the DSM's, which must be the poses'):
// each cell's centre at its DSM height is coloured from the image that sees it most nearly from
// above (the camera nearest to it horizontally among those it projects into, bilinear sampling).
// Not a true orthophoto: there is no occlusion test, so beside walls and steep faces a cell may
// take the colour of what stands in front of it in that view. Cells without height, or seen by no
// image, are transparent (alpha 0).
ColourRaster orthomosaic(const Raster& dsm, const Camera& camera, const std::vector<DenseImage>& images, ProgressStyle progress = ProgressStyle::Auto);

}  // namespace pitlab::estimators
