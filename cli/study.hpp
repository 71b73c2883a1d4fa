// End-to-end accuracy studies: a study YAML names a scene, a flight and the survey's processing;
// the runner takes them through the stages in order, each stage a pitlab subcommand writing into
// its own folder of the study directory with a manifest, and the report stage compares everything
// with the truth (docs/studies.md).
//
// Study YAML (unknown keys are errors; paths are relative to the study file):
//   name: pool_raycast
//   seed: 5                          # optional: replaces the flight's seed (noise, telemetry)
//   scene: ../pool.yaml              # scene YAML (scenes/scene.hpp)
//   flight: ../../flights/pool_quick.yaml   # flight YAML (sim/survey.hpp)
//   set: {flight.plan.altitude_agl_m: 40}   # optional overrides of the two files by dotted key
//   simulation: raycast              # raycast (the fast path, sim/raycast.hpp) | render (POV-Ray)
//   reconstruction: {method: pitlab, features: sift, max_features: 4000, refine: [],
//                    prior_sigma_h_m: 0.025, prior_sigma_v_m: 0.05}        # render only
//                   or {method: colmap, model: DIR, fused: PLY}  # a COLMAP text model of the same flight, imported
//                   or {method: cloud, cloud: FILE, frame: F}  # any tool's georeferenced cloud of the flight
//   dense: imported                  # with fused: that cloud instead of pitlab's dense matching
//   georeferencing: {method: gcp-ba, gnss_sigma_h_m: 0.025, gnss_sigma_v_m: 0.05}   # render only
//   dense: {step_px: 2, partners: 1, matcher: sgm}   # render only; or dense: none (DSM from the sparse points);
//                                    # matcher: patchmatch takes pm_stride: 2 (or 1: a plane at every pixel)
//                                    # pm_smoothing_px: 0 (0.8 for POV-Ray's images) and
//                                    # pm_bilateral_sigma: 0 (grey levels; 12 on the pool: walls)
//   cloud: {clip: extent, outliers: {neighbours: 8, n_sigma: 3}}   # or clip: none, outliers: none
//   dsm: {resolution_m: 0.1, method: tin}
//   volume: {truth: pool_below_deck, plane_z_m: 0.0, area: extent}   # the truth volume it estimates
//   epoch: floor_cut                  # optional: a later epoch, flown, ICP-aligned, differenced
//   m3c2: {normal_scale_m: 3, projection_scale_m: 2, max_depth_m: 6, core_spacing_m: 2,
//          external: {rtk_sigma_xy_m: 0.03, rtk_sigma_z_m: 0.05, alpha: 0.05}}   # with epoch; or external: none
//   gates: ../gates/pool.yaml        # optional: accuracy gates on report.json (validation/gates.hpp)
#pragma once

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include "pitlab/core/error.hpp"
#include "pitlab/core/frame.hpp"
#include "pitlab/core/mesh.hpp"
#include "pitlab/core/polygon.hpp"
#include "pitlab/core/ray_caster.hpp"
#include "pitlab/core/transform.hpp"

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace pitlab::cli::study {

enum class Simulation { Raycast, Render };

struct ReconstructionSpec {
  std::string method = "pitlab";    // pitlab | colmap (an imported COLMAP text model of the flight) | cloud (any tool's cloud of it)
  std::filesystem::path model;      // colmap: the text model's folder (absolute)
  std::filesystem::path fused;      // colmap: its dense cloud in the model's frame (optional; dense: imported)
  std::filesystem::path cloud;      // cloud: the file (absolute), georeferenced
  std::string cloud_frame;          // cloud: its frame when the file names none
  std::string features = "sift";
  int max_features = 4000;
  std::vector<std::string> refine;  // focal, principal, radial
  // nominal: the camera's specification (focal length, sensor) without lens distortion, what a
  // survey starts from; flight: the flight's true camera, a perfect pre-calibration.
  std::string calibration = "nominal";
  double prior_sigma_h_m = 0.025, prior_sigma_v_m = 0.05;
};

struct GeorefSpec {
  std::string method = "gcp-ba";  // helmert | gcp-ba
  double gnss_sigma_h_m = 0.025, gnss_sigma_v_m = 0.05;
};

// Dense matching of the georeferenced model (render only; estimators/dense.hpp); off: the DSM is
// made from the sparse points.
struct DenseSpec {
  bool enabled = true;
  bool imported = false;  // dense: imported: the reconstruction's own fused cloud (georef/model/fused.ply)
  int step_px = 2;
  int partners = 1;  // depth maps per image (estimators/dense.hpp)
  std::string matcher = "sgm";  // sgm or patchmatch (estimators/dense.hpp DenseMatcher)
  int pm_stride = 2;            // PatchMatch: a plane every pm_stride pixels (DenseOptions::pm_stride)
  double pm_smoothing_px = 0.0; // PatchMatch: images smoothed first (DenseOptions::pm_smoothing_px; rendered scenes)
  double pm_bilateral_sigma = 0.0; // PatchMatch: bilateral NCC's grey-level sigma (DenseOptions::pm_bilateral_sigma)
};

// The cloud the DSM is made from, cleaned: clipped to the scene's extent, statistical outliers
// removed (estimators/filter.hpp).
struct CloudSpec {
  bool clip = true;
  bool outliers = true;
  int neighbours = 8;
  double n_sigma = 3.0;
};

struct DsmSpec {
  std::optional<double> resolution_m;  // default: the truth DSM's cells (scene dsm_resolution_m)
  std::optional<double> max_edge_m;    // TIN: longest interpolated edge (default or `auto`: 5 x the mean point spacing)
  std::string method = "tin";
};

// The volume between a horizontal reference plane and the surface below it, net of what lies
// above it (-net of the DoD surface - plane), over the DSM's whole extent or inside the scene's
// volume mask. Over the extent, a basin's smeared walls and the noise of the flat ground around it
// cancel (both are zero-mean about the plane); inside the exact outline they do not: the cells
// just inside the rim lose the depth the TIN spreads across the wall (about 1 % for the pool).
// With a later epoch (Study::epoch), the volume is the DoD later - first over the extent and
// its truth the epoch's net change (scene truth.json); `truth` and `plane_z_m` are not used.
struct VolumeSpec {
  std::string truth;  // name of the scene's truth volume
  double plane_z_m = 0.0;
  bool inside_mask = false;  // area: extent (default) | mask
  // plane: truth (plane_z_m in the scene's frame, default) | surveyed: the median height of the
  // DSM's cells outside the volume mask (the deck round a pool), as seed 000 measured its pool
  // against its own deck: the georeferencing's vertical datum error cancels.
  bool plane_surveyed = false;
  // stable: ground whose DoD (or DSM - plane) values are its errors, for the random and
  // correlated terms (pitlab volume --stable): "outside_mask" (the rest of the area outside the
  // scene's volume mask: a pool's deck), "unchanged" (two epochs: the scene's map of the works,
  // scene/epochs/<epoch>/stable.tif), a polygon file (absolute path), or empty (none measured).
  std::string stable;
  bool correct_bias = false;  // subtract the stable ground's median (pitlab volume --correct-bias)
};

// M3C2 between the two epochs (estimators/m3c2.hpp; needs Study::epoch), as seed 002 runs it: the
// two independently georeferenced clouds, without fine registration, core points on a grid, and
// the external test from each epoch's check points (flight/georef.json, flight_epoch/georef.json)
// with the RTK sigmas of the check points themselves.
struct M3C2Spec {
  std::vector<double> normal_scales_m = {3.0};
  double projection_scale_m = 2.0, max_depth_m = 6.0, core_spacing_m = 2.0;
  bool external = true;
  double rtk_sigma_xy_m = 0.03, rtk_sigma_z_m = 0.05, alpha = 0.05;
};

struct Study {
  std::filesystem::path file;
  std::string name;
  std::optional<std::uint64_t> seed;
  std::filesystem::path scene_file, flight_file;
  nlohmann::json set;        // dotted key -> value, as given
  std::string realism;                  // the realism profile's name (empty: none)
  std::filesystem::path realism_file;   // its file (scenes/realism/<name>.yaml or the study's path)
  std::string scene_yaml, flight_yaml;  // the resolved files' text (overrides and seed applied)
  Frame scene_frame;                    // ENU at the scene's anchor (the truth's frame)
  double target_size_m = 1.0;           // the scene's checkerboard targets' diameter (target measurement)
  std::string flight_area = "scene/extent.geojson";  // the polygon the flight covers (dense holes report)
  Simulation simulation = Simulation::Raycast;
  ReconstructionSpec reconstruction;
  GeorefSpec georef;
  DenseSpec dense;
  CloudSpec cloud;
  DsmSpec dsm;
  std::optional<VolumeSpec> volume;
  // A later epoch of the scene, flown again (seed + 1000: independent noise and georeferencing
  // draw), aligned onto the first by trimmed ICP and differenced (ray-cast studies).
  std::string epoch;
  std::string flight_epoch_yaml;
  // The ground ICP aligns the epochs on (icp: {stable: ...}): empty for all of it, else the
  // stable ground as a path relative to the study folder or absolute (pitlab icp --stable-area).
  std::string icp_stable;
  std::optional<M3C2Spec> m3c2;
  std::filesystem::path gates;  // empty: none
  nlohmann::json config;        // the study file as read, for the report
};

// Reads and checks a study, its scene and its flight (errors name file:line:column and the key).
Study load_study(const std::filesystem::path& file);

// One step of a study: a pitlab subcommand (args after "pitlab"), run in `dir`, whose result is
// valid while the hash of its command line and of the contents of `inputs` is unchanged.
struct Stage {
  std::string name;
  std::vector<std::string> args;
  std::vector<std::filesystem::path> inputs;  // files or folders the stage reads
  std::vector<std::filesystem::path> outputs; // what must exist for a cached result to count
};

// The stages of `s` in order; paths are relative to the study folder.
std::vector<Stage> plan_stages(const Study& s);

struct RunOptions {
  std::string from;            // re-run from this stage on (empty: only what changed)
  std::string log_level = "info";
  int threads = 0;
  bool dry_run = false;        // list the stages and which would run; run nothing
  // Stage folders shared between studies (a sweep's runs): a stage whose key (command and input
  // contents) is there is taken from it (hard links) instead of being run, and a stage that runs
  // is stored there. Empty: none.
  std::filesystem::path shared_cache;
};

// Sets `path` (dotted, below the document root) in `doc`, creating mappings on the way; errors
// name `where`.
void set_dotted(YAML::Node doc, const std::string& path, const YAML::Node& value, const Location& where);

// Loads `text` (a YAML document not on disk) with `load` through a temporary file; an InputError
// is raised again at `where`, with `prefix` before the loader's message and the temporary file's
// name in it replaced by `shown_as`.
void load_text_at(const std::string& text, const std::function<void(const std::filesystem::path&)>& load, const std::string& shown_as,
                  const Location& where, const std::string& prefix = "");

struct ChildResult {
  int exit_code = 0;
  std::string error;  // the child's last "pitlab: ... error" line on stderr, without the prefix
};

// Runs this pitlab executable with `args` in `cwd`, its stdout and stderr going to `log` and, with
// `echo`, to this process's (the child's own error line is held back for the caller to report).
ChildResult run_child(const std::vector<std::string>& args, const std::filesystem::path& cwd, const std::filesystem::path& log, bool echo = true);

// Termination signals (SIGINT, SIGTERM, SIGHUP) that reach a runner while run_child runs stages
// are forwarded to each stage's process group; the runner waits for the stages to end. interrupted()
// is the first such signal (0: none); end_as_interrupted() ends this process by it (the exit
// status a shell expects of a killed program), after the caller has recorded what was finished.
int interrupted();
void end_as_interrupted();

// An exclusive lock on a study or sweep folder (DIR/.lock, flock), held until this process and
// every stage it started have ended; a second runner on the folder is an Error naming it.
class RunLock {
 public:
  RunLock(const std::filesystem::path& dir, const std::string& what);
  ~RunLock();
  RunLock(const RunLock&) = delete;
  RunLock& operator=(const RunLock&) = delete;

 private:
  int fd_ = -1;
};

// Runs the study into `out`; returns the process exit code (0, or 1 when a stage or a gate
// failed). Throws InputError for bad studies.
int run_study(const Study& s, const std::filesystem::path& out, const RunOptions& options);

// All stage names a study can have, in order (for --from and messages).
const std::vector<std::string>& stage_names();

// The benchmark scores of a dense cloud (validation/dense_score.hpp) as report.json's
// dense.score: `inside` in the estimate's frame, moved by `truth_from_estimate` onto the truth;
// the camera from the COLMAP model in `colmap_dir`; samples seen by 2 of the `truth_poses`
// (pitlab.true_poses) inside `extent`; tau = 0.5, 1, 2, 5 x `gsd_m`. Null when the model has no camera.
nlohmann::json dense_score_json(const std::vector<Eigen::Vector3d>& inside, const Similarity3& truth_from_estimate, const Mesh& mesh,
                                const RayCaster& caster, const std::filesystem::path& colmap_dir, const std::filesystem::path& truth_poses,
                                const Polygon& extent, double gsd_m);

// report.json of a finished study (the report stage): every number against the truth.
nlohmann::json build_report(const Study& s, const std::filesystem::path& out, const nlohmann::json& stages);

}  // namespace pitlab::cli::study
