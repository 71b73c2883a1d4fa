// A dense cloud scored against the true surface as the multi-view stereo benchmarks score one
// (ETH3D: Schoeps et al. 2017, CVPR; Tanks and Temples: Knapitsch et al. 2017, ACM TOG 36(4)):
//   accuracy     the share of the cloud's points within tau of the true surface (its mesh);
//   completeness the share of true-surface samples within tau of a point, counting only the
//                samples the cameras saw (in at least `min_views` images: inside the frame, in
//                front of the camera, facing it and not hidden by the mesh), so that what no
//                image showed (under an overhang, beyond the flight) is not held against the cloud;
//   F-score      their harmonic mean, 2 a c / (a + c).
// Each at every tau given (the study: 0.5, 1, 2 and 5 GSD), and per slope class of the true surface
// (the slope of the nearest mesh face, for a point; of its face, for a sample), which tells which
// surfaces a matcher loses (flat ground, slopes, bench faces). Frame and units: the mesh's (local
// ENU metres in scenes/); the points must already be in it (e.g. moved by the similarity of the
// estimated onto the true camera centres, validation/poses.hpp).
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "pitlab/core/camera.hpp"
#include "pitlab/core/mesh.hpp"
#include "pitlab/core/polygon.hpp"
#include "pitlab/core/pose.hpp"
#include "pitlab/core/ray_caster.hpp"

namespace pitlab::validation {

struct SlopeClass {
  std::string name;
  double min_deg = 0.0, max_deg = 90.0;  // slope of the surface from horizontal, [min, max)
};

struct DenseScoreOptions {
  std::vector<double> tau_m;             // thresholds (metres), at least one, each > 0
  double sample_spacing_m = 0.5;         // mean spacing of the true-surface samples (area / spacing^2 per face)
  int min_views = 2;                     // images that must see a sample for it to count
  std::vector<SlopeClass> classes{{"flat (< 20 deg)", 0.0, 20.0}, {"slopes (20-55 deg)", 20.0, 55.0}, {"steep (>= 55 deg)", 55.0, 90.01}};
  std::optional<Polygon> area;           // only points and samples inside it (x, y)
  std::uint64_t seed = 1;                // where on each face the samples fall
};

struct DenseScoreAt {
  double tau_m = 0.0, accuracy = 0.0, completeness = 0.0, f_score = 0.0;
};

struct DenseScoreClass {
  std::string name;
  std::size_t points = 0, samples = 0;   // points whose nearest face, samples whose face, is of the class
  std::vector<DenseScoreAt> at;          // per tau; accuracy / completeness NaN where the class has no point / sample
};

struct DenseScore {
  std::size_t points = 0, samples = 0;   // inside the area; samples: those seen in >= min_views images
  std::size_t samples_unseen = 0;        // samples left out because fewer images saw them
  std::vector<DenseScoreAt> at;          // per tau, whole cloud
  std::vector<DenseScoreClass> classes;
};

// `points` in the mesh's frame; `poses` the cameras' true poses with their `camera` (used only to
// decide which samples an image shows). Throws InputError on no tau, a tau <= 0, a spacing <= 0
// or so fine that the mesh would need more than 50 million samples, no point, or no sample seen.
DenseScore score_dense(const std::vector<Eigen::Vector3d>& points, const Mesh& truth, const RayCaster& truth_caster, const Camera& camera,
                       const std::vector<Pose>& poses, const DenseScoreOptions& options);

}  // namespace pitlab::validation
