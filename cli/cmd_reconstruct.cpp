// pitlab reconstruct IMAGES_DIR [--images-csv F] --camera PRESET|FILE -o DIR: sparse reconstruction
// of an image set (estimators/reconstruction.hpp) written as pitlab JSON, PLY and a COLMAP model.
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <fmt/format.h>
#include <memory>

#include "command.hpp"
#include "pitlab/core/config.hpp"
#include "pitlab/core/atomic_file.hpp"
#include "pitlab/core/error.hpp"
#include "pitlab/core/gcp_io.hpp"
#include "pitlab/core/image_list.hpp"
#include "pitlab/core/text.hpp"
#include "pitlab/estimators/model_io.hpp"
#include "pitlab/estimators/reconstruction.hpp"
#include "pitlab/estimators/targets.hpp"
#include "pitlab/sim/camera_model.hpp"
#include "pitlab/sim/survey.hpp"

namespace pitlab::cli {
namespace fs = std::filesystem;
namespace {

// The camera of `spec` (a preset name, a camera YAML or a flight YAML) at the resolution of
// images `width` px wide: the sensor's intrinsics scaled to the image (a preset describes the
// full-resolution sensor; the images may be downsampled).
Camera camera_for(const std::string& spec, int width, int height) {
  sim::SensorModel sensor;
  std::optional<double> scale;  // a flight file states its render scale
  if (fs::exists(spec)) {
    const ConfigNode root = ConfigNode::load(spec);
    if (root.has("fx_px")) {
      // Calibrated in pixels (core/camera.hpp): scaled to the images, nothing else assumed.
      const Camera calibrated = parse_calibrated_camera(root);
      try {
        return scaled_to(calibrated, width, height);
      } catch (const InputError& e) {
        throw InputError({spec}, "--camera: " + e.message());
      }
    }
    if (root.has("plan")) {
      const sim::CameraChoice c = sim::load_flight(spec).camera;
      sensor = c.sensor, scale = c.scale;
    } else {
      sensor = sim::parse_camera(root).sensor;
      root.finish();
    }
  } else {
    try {
      sensor = sim::camera_preset(spec);
    } catch (const std::invalid_argument& e) {
      throw InputError({}, fmt::format("--camera: '{}' is neither a file nor a preset ({})", spec, e.what()));
    }
  }
  if (!scale) {
    // The scale whose rounded image size is the images': the overlap of the intervals that round
    // to the width and to the height (an aspect ratio that differs has none).
    const double lo = std::max((width - 0.5) / sensor.width_px, (height - 0.5) / sensor.height_px);
    const double hi = std::min((width + 0.5) / sensor.width_px, (height + 0.5) / sensor.height_px);
    scale = lo < hi ? 0.5 * (lo + hi) : static_cast<double>(width) / sensor.width_px;
  }
  const Camera c = sim::intrinsics(sensor, *scale);
  if (c.width_px != width || c.height_px != height)
    throw InputError({}, fmt::format("--camera: the images are {} x {} px, but {} at scale {:.4f} is {} x {} px (the intrinsics do not fit: "
                                     "aspect ratio or size differs)",
                                     width, height, sensor.model, *scale, c.width_px, c.height_px));
  return c;
}

bool is_image(const fs::path& p) {
  const std::string e = lower_extension(p);
  return e == ".jpg" || e == ".jpeg" || e == ".png" || e == ".tif" || e == ".tiff";
}

}  // namespace

std::pair<std::string, std::size_t> measure_targets_csv(const std::string& gcps_path, double diameter_m, double position_sigma_m,
                                                        const estimators::Reconstruction& rec) {
  const estimators::Component& c = rec.components.front();
  // Targets are predicted in the model's frame: the GNSS frame itself when the priors put the
  // model there, else through the similarity from the model's camera centres onto the GNSS
  // positions (what a tool does with the EXIF GPS to find targets before any GCP is marked).
  const Similarity3 model_from_gnss = estimators::model_from_positions(rec, c);
  const GcpSet gcps = read_gcp_csv(gcps_path);
  const FrameConverter to_gnss(gcps.frame, rec.positions_frame);
  std::vector<estimators::TargetPoint> targets;
  for (const auto& g : gcps.points) targets.push_back({g.id, model_from_gnss * to_gnss(g.position)});
  std::vector<fs::path> paths;
  for (const auto& i : rec.images) paths.push_back(i.path);
  estimators::TargetOptions o;
  o.target_diameter_m = diameter_m;
  o.model_units_per_m = model_from_gnss.scale;
  o.position_sigma_m = position_sigma_m;
  const auto obs = estimators::measure_targets(paths, c.model.poses, c.model.camera, targets, o);
  std::string csv = "# measured target centres; pixels with the centre of the top-left pixel at (0, 0) (OpenCV)\n"
                    "id,image,x_px,y_px,predicted_x_px,predicted_y_px,harmonic_share\n";
  for (const auto& ob : obs)
    csv += fmt::format("{},{},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f}\n", ob.id, rec.images[static_cast<std::size_t>(ob.image)].name, ob.pixel.x(),
                       ob.pixel.y(), ob.predicted.x(), ob.predicted.y(), ob.harmonic_share);
  return {csv, obs.size()};
}


std::vector<estimators::ImageInput> survey_images(const fs::path& dir, const std::string& images_csv, bool require_files, Frame& frame) {
  if (!fs::is_directory(dir)) throw InputError({dir.string()}, "not a folder of images");
  std::vector<estimators::ImageInput> images;
  frame = Frame{};
  if (!images_csv.empty()) {
    const ImageList list = read_image_list(images_csv);
    frame = list.frame;
    for (const auto& r : list.images) {
      if (require_files && !fs::exists(dir / r.name)) throw InputError({images_csv}, fmt::format("image '{}' is not in {}", r.name, dir.string()));
      images.push_back({dir / r.name, r.name, r.position});
    }
  } else {
    for (const auto& e : fs::directory_iterator(dir))
      if (e.is_regular_file() && is_image(e.path())) images.push_back({e.path(), e.path().filename().string(), std::nullopt});
    std::sort(images.begin(), images.end(), [](const auto& x, const auto& y) { return x.name < y.name; });
  }
  return images;
}

Runner add_reconstruct(CLI::App& app) {
  auto* sub = app.add_subcommand("reconstruct", "sparse reconstruction: features, matching, structure from motion, bundle adjustment");
  struct Args {
    std::string images, images_csv, camera, out, cache, pairs = "auto", features = "sift", targets;
    bool nominal_lens = false;
    double target_diameter_m = 1.0;
    std::optional<double> ground_height_m;
    int max_features = 4000, nearest = 20;
    double ratio = 0.6, prior_h = 0.05, prior_v = 0.10;
    bool no_priors = false, video = false;
    std::vector<std::string> refine;
  };
  auto a = std::make_shared<Args>();
  sub->add_option("IMAGES_DIR", a->images, "folder of the images")->required();
  sub->add_option("--images-csv", a->images_csv, "image list: name and optional GNSS position columns (core/image_list.hpp)");
  sub->add_option("--camera", a->camera, "camera preset (e.g. dji_fc6310s), camera YAML or flight YAML")->required();
  sub->add_flag("--nominal-lens", a->nominal_lens, "start from the camera's nominal intrinsics without its lens distortion (a flight file's "
                                                   "distortion is the truth: leave it to self-calibration, --refine radial)");
  sub->add_option("-o,--output", a->out, "output directory")->required();
  sub->add_option("--cache", a->cache, "feature cache folder (default: OUTPUT/cache)");
  sub->add_option("--pairs", a->pairs, "auto | exhaustive | footprint | nearest | sequential")
      ->check(CLI::IsMember({"auto", "exhaustive", "footprint", "nearest", "sequential"}));
  sub->add_option("--ground-height-m", a->ground_height_m, "mean ground height in the image list's frame: footprint pair selection");
  sub->add_option("--nearest", a->nearest, "nearest: neighbours per image by GNSS position")->check(CLI::PositiveNumber);
  sub->add_option("--features", a->features, "sift | orb | akaze")->check(CLI::IsMember({"sift", "orb", "akaze"}));
  sub->add_option("--max-features", a->max_features, "features per image")->check(CLI::PositiveNumber);
  sub->add_option("--ratio", a->ratio, "Lowe's ratio test threshold")->check(CLI::Range(0.1, 1.0));
  sub->add_flag("--video", a->video, "the images are video frames in time order: KLT tracking and keyframes at 3 degrees (seed 003) "
                                     "instead of descriptor matching");
  sub->add_flag("--no-priors", a->no_priors, "do not use the GNSS positions as camera-centre priors (model in an arbitrary frame)");
  sub->add_option("--prior-sigma-h", a->prior_h, "horizontal sigma of the GNSS positions, m")->check(CLI::PositiveNumber);
  sub->add_option("--prior-sigma-v", a->prior_v, "vertical sigma of the GNSS positions, m")->check(CLI::PositiveNumber);
  sub->add_option("--refine", a->refine, "self-calibration in the bundle adjustment: focal, principal, radial (comma-separated); "
                  "needs obliques, cross-hatch or relief (docs/reconstruction.md)")
      ->delimiter(',')
      ->check(CLI::IsMember({"focal", "principal", "radial"}));
  sub->add_option("--targets", a->targets, "GCP/check-point CSV: measure these targets in the images (targets.csv)");
  sub->add_option("--target-diameter-m", a->target_diameter_m, "diameter of the checkerboard targets")->check(CLI::PositiveNumber);
  return [a]() {
    const fs::path dir(a->images);
    Frame frame;
    const std::vector<estimators::ImageInput> images = survey_images(dir, a->images_csv, true, frame);
    if (images.empty()) throw InputError({dir.string()}, "no images (.jpg, .png, .tif) found");
    const cv::Mat first = cv::imread(images.front().path.string(), cv::IMREAD_GRAYSCALE);
    if (first.empty()) throw InputError({images.front().path.string()}, "not an image OpenCV can read");
    Camera camera = camera_for(a->camera, first.cols, first.rows);
    if (a->nominal_lens) camera.distortion = {};  // what a camera's specification gives; self-calibration finds the rest

    estimators::ReconstructionOptions o;
    o.features.type = a->features == "orb" ? estimators::FeatureType::Orb : a->features == "akaze" ? estimators::FeatureType::Akaze
                                                                                                    : estimators::FeatureType::Sift;
    o.features.max_features = a->max_features;
    o.matching.ratio = a->ratio;
    o.pairs = a->pairs == "exhaustive" ? estimators::PairMode::Exhaustive
              : a->pairs == "nearest"  ? estimators::PairMode::Nearest
              : a->pairs == "footprint" ? estimators::PairMode::Footprint
              : a->pairs == "sequential" ? estimators::PairMode::Sequential
                                         : estimators::PairMode::Auto;
    o.nearest = a->nearest;
    o.ground_height_m = a->ground_height_m;
    for (const auto& r : a->refine) {
      if (r == "focal") o.sfm.bundle.refine_focal = true;
      if (r == "principal") o.sfm.bundle.refine_principal_point = true;
      if (r == "radial") o.sfm.bundle.refine_radial = true;
    }
    o.position_priors = !a->no_priors;
    o.prior_sigma_m = {a->prior_h, a->prior_h, a->prior_v};
    const fs::path out(a->out);
    o.cache_dir = a->cache.empty() ? out / "cache" : fs::path(a->cache);
    const estimators::Reconstruction rec =
        a->video ? estimators::reconstruct_video(images, frame, camera, o) : estimators::reconstruct(images, frame, camera, o);
    // Targets are measured before anything is written, so that a failure leaves no model behind.
    std::pair<std::string, std::size_t> targets;
    // The search window: 3 x the positions' 3D sigma (a vertical error tilts and shifts the GNSS
    // frame, which moves oblique predictions sideways: seen 1.75 m off with DGPS at 150 m).
    if (!a->targets.empty() && !rec.components.empty()) targets = measure_targets_csv(a->targets, a->target_diameter_m, std::sqrt(2 * a->prior_h * a->prior_h + a->prior_v * a->prior_v), rec);
    const std::size_t target_observations = targets.second;
    auto files = estimators::write_reconstruction(out, rec);
    if (!targets.first.empty()) {
      write_text_atomically(out / "targets.csv", targets.first);
      files.push_back(out / "targets.csv");
    }

    fmt::print("camera:  {} at {} x {} px, f = {:.1f} px\n", camera.model, camera.width_px, camera.height_px, camera.fx_px);
    if (!a->refine.empty() && !rec.components.empty()) {
      const Camera& c = rec.components.front().model.camera;
      fmt::print("refined: f = {:.2f} x {:.2f} px, principal point ({:.2f}, {:.2f}), k1 {:.5f}, k2 {:.5f}\n", c.fx_px, c.fy_px, c.cx_px, c.cy_px,
                 c.distortion.k1, c.distortion.k2);
    }
    if (a->video)
      fmt::print("video:   {} keyframes of {} frames, {} of {} keyframe links verified; {} tracks\n", rec.images.size(), images.size(),
                 rec.verified_pairs, rec.candidate_pairs, rec.tracks);
    else
      fmt::print("pairs:   {} candidates, {} verified; {} tracks\n", rec.candidate_pairs, rec.verified_pairs, rec.tracks);
    for (std::size_t k = 0; k < rec.components.size(); ++k) {
      const auto& m = rec.components[k].model;
      fmt::print("model {}: {} of {} images, {} points, reprojection RMSE {:.3f} px, frame {}\n", k + 1, m.registered(), rec.images.size(),
                 m.points.size(), m.reprojection_rmse_px, m.georeferenced ? frame.to_string() : "arbitrary");
    }
    if (rec.components.size() > 1) fmt::print("warning: the block broke into {} components (see reconstruction.json)\n", rec.components.size());
    if (!rec.unregistered.empty()) {
      std::string names;
      for (int i : rec.unregistered) names += (names.empty() ? "" : ", ") + rec.images[static_cast<std::size_t>(i)].name;
      fmt::print("unregistered: {} images: {}\n", rec.unregistered.size(), names);
    }
    if (!a->targets.empty()) fmt::print("targets: {} target observations measured\n", target_observations);
    fmt::print("times:   features {:.1f} s, matching {:.1f} s, tracks {:.1f} s, sfm {:.1f} s\n", rec.times.features_s, rec.times.matching_s,
               rec.times.tracks_s, rec.times.sfm_s);
    fmt::print("wrote:   {}\n", files.front().string());
    for (std::size_t k = 1; k < files.size(); ++k) fmt::print("         {}\n", files[k].string());
    return rec.components.empty() ? 1 : 0;
  };
}

}  // namespace pitlab::cli
