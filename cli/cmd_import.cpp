// pitlab import colmap|odm|ply ...: other tools' reconstructions, so that pitlab judges any method
// against the same truth (docs/reconstruction.md, "Imports").
//   colmap MODEL_DIR --images DIR [--images-csv CSV] [--targets GCPS.csv] -o OUT
//       a COLMAP text model as a pitlab reconstruction folder (reconstruction.json, sparse.ply,
//       colmap/, targets.csv), which pitlab georef, densify and the study's report take as they
//       take pitlab reconstruct's; a dense cloud of the model (--fused, e.g. COLMAP's fused.ply)
//       comes along as fused.ply, and pitlab georef moves it into the GCPs' frame with the model.
//   bundler BUNDLE_OUT --list LIST_TXT --images DIR [...as colmap] -o OUT
//       a Bundler camera solution (bundle.out v0.3 and its image list, as Metashape, Pix4D,
//       RealityCapture, OpenMVG and COLMAP export it) the same way.
//   opensfm RECONSTRUCTION_JSON [--tracks TRACKS_CSV] --images DIR [...as colmap] -o OUT
//       OpenSfM's (OpenDroneMap's opensfm/) camera solution the same way.
//   metashape CAMERAS_XML --images DIR [...as colmap] [--to FRAME] -o OUT
//       Agisoft Metashape's camera export the same way; its markers' projections become
//       targets.csv (unless --targets measures pitlab's own), which pitlab georef reads; --to
//       applies the chunk's own georeferencing (its transform) instead.
//   odm PROJECT_DIR [--cloud PLY] [--to FRAME] -o OUT
//       an OpenDroneMap point cloud in its UTM frame (odm_georeferencing/coords.txt) as OUT/cloud.ply.
//   ply CLOUD --frame FRAME [--to FRAME] -o OUT
//       any PLY/CSV/XYZ cloud with a stated frame as OUT/cloud.ply.
// Each writes OUT/import.json (schema pitlab.import): the tool, the sources with their hashes,
// the frames and the counts.
#include <fmt/format.h>

#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "command.hpp"
#include "pitlab/core/atomic_file.hpp"
#include "pitlab/core/cloud_io.hpp"
#include "pitlab/core/config.hpp"
#include "pitlab/core/error.hpp"
#include "pitlab/core/metashape_io.hpp"
#include "pitlab/core/odm_io.hpp"
#include "pitlab/core/opensfm_io.hpp"
#include "pitlab/core/rng.hpp"
#include "pitlab/core/text.hpp"
#include "pitlab/estimators/model_io.hpp"
#include "pitlab/estimators/reconstruction.hpp"

namespace pitlab::cli {
namespace fs = std::filesystem;
using json = nlohmann::json;
namespace {

std::string hash_of(const fs::path& p) { return fmt::format("{:016x}", fnv1a64(read_file(p))); }

void write_import(const fs::path& out, const PointCloud& cloud, json j) {
  fs::create_directories(out);
  write_cloud(out / "cloud.ply", cloud);
  j["schema"] = "pitlab.import", j["schema_version"] = 1;
  j["frame"] = cloud.frame.to_string(), j["points"] = cloud.size(), j["cloud"] = "cloud.ply";
  write_text_atomically(out / "import.json", j.dump(1) + "\n");
  fmt::print("import:  {} points in frame {}\nwrote:   {}\n         {}\n", cloud.size(), cloud.frame.to_string(), (out / "cloud.ply").string(),
             (out / "import.json").string());
}

}  // namespace

Runner add_import(CLI::App& app) {
  auto* sub = app.add_subcommand("import", "other tools' reconstructions (COLMAP, Bundler, OpenSfM, Metashape, OpenDroneMap, any PLY/CSV cloud) for pitlab to judge");
  sub->require_subcommand(1, 1);
  struct Args {
    std::string model, bundle, list, opensfm_json, tracks, metashape_xml, images, images_csv, targets, fused, out, project, cloud, frame, to, coordinates = "auto";
    double target_diameter_m = 1.0;
  };
  auto a = std::make_shared<Args>();
  // The options every camera-solution import shares: the survey's images, targets to measure, an
  // optional dense cloud in the model's frame, the output.
  auto model_options = [a](CLI::App* c, const std::string& targets_help, const std::string& fused_help) {
    c->add_option("--images", a->images, "folder of the model's images")->required();
    c->add_option("--images-csv", a->images_csv, "image list with GNSS positions (core/image_list.hpp): the survey's images");
    c->add_option("--targets", a->targets, targets_help);
    c->add_option("--target-diameter-m", a->target_diameter_m, "diameter of the checkerboard targets")->check(CLI::PositiveNumber);
    if (!fused_help.empty()) c->add_option("--fused", a->fused, fused_help)->check(CLI::ExistingFile);
    c->add_option("-o,--output", a->out, "output directory")->required();
  };
  const std::string measure = "GCP/check-point CSV: measure these targets in the images (targets.csv)";
  const std::string fused = "a dense cloud in the model's frame: georef moves it with the model";
  auto* colmap = sub->add_subcommand("colmap", "a COLMAP text model as a pitlab reconstruction folder (for pitlab georef and densify)");
  colmap->add_option("MODEL_DIR", a->model, "COLMAP text model: cameras.txt, images.txt, points3D.txt")->required();
  model_options(colmap, measure, "a dense cloud in the model's frame (COLMAP stereo_fusion's fused.ply): georef moves it with the model");
  auto* bundler = sub->add_subcommand("bundler", "a Bundler camera solution (bundle.out v0.3 + list.txt) as a pitlab reconstruction folder");
  bundler->add_option("BUNDLE_OUT", a->bundle, "Bundler's bundle.out (v0.3)")->required();
  bundler->add_option("--list", a->list, "its image list (list.txt: one image per camera, in order)")->required();
  model_options(bundler, measure, fused);
  auto* opensfm = sub->add_subcommand("opensfm", "OpenSfM's camera solution (reconstruction.json [+ tracks.csv]) as a pitlab reconstruction folder");
  opensfm->add_option("RECONSTRUCTION_JSON", a->opensfm_json, "OpenSfM's reconstruction.json (the first reconstruction of its list)")->required();
  opensfm->add_option("--tracks", a->tracks, "its tracks.csv: the observations (without it the model has none)")->check(CLI::ExistingFile);
  model_options(opensfm, measure, fused);
  auto* metashape = sub->add_subcommand("metashape", "Agisoft Metashape's camera export (Agisoft XML) as a pitlab reconstruction folder");
  metashape->add_option("CAMERAS_XML", a->metashape_xml, "Metashape's cameras.xml (File > Export > Export Cameras, Agisoft XML)")->required();
  model_options(metashape, "GCP/check-point CSV: measure these targets in the images instead of using Metashape's markers", "");
  metashape->add_option("--to", a->to, "apply the chunk's transform (Metashape's georeferencing) and write the poses in this frame: "
                                      "ENU(lat,lon,h) or ECEF for a chunk in a geographic or projected CRS, LOCAL(name) for one in a local grid");
  auto* odm = sub->add_subcommand("odm", "an OpenDroneMap point cloud in its UTM frame");
  odm->add_option("PROJECT_DIR", a->project, "ODM project folder (odm_georeferencing/coords.txt)")->required();
  odm->add_option("--cloud", a->cloud, "the cloud (default: odm_filterpoints/point_cloud.ply)");
  odm->add_option("--coordinates", a->coordinates, "auto | offset | absolute: whether the cloud's x, y omit coords.txt's offset "
                                                    "(auto: offset unless |x| > 100 km)")
      ->check(CLI::IsMember({"auto", "offset", "absolute"}));
  odm->add_option("--to", a->to, "output frame (e.g. the scene's ENU)");
  odm->add_option("-o,--output", a->out, "output directory")->required();
  auto* ply = sub->add_subcommand("ply", "a PLY/CSV/XYZ cloud with a stated frame");
  ply->add_option("CLOUD", a->cloud, "the cloud")->required();
  ply->add_option("--frame", a->frame, "its frame when the file names none: ENU(lat,lon,h), ECEF, WGS84, UTM<zone><N|S>, EPSG:<code>");
  ply->add_option("--to", a->to, "output frame");
  ply->add_option("-o,--output", a->out, "output directory")->required();
  return [a, colmap, bundler, opensfm, metashape, odm]() {
    const fs::path out(a->out);
    if (colmap->parsed() || bundler->parsed() || opensfm->parsed() || metashape->parsed()) {
      // Listed images may lack their files: the model's own are checked, the others are unregistered.
      Frame frame;
      const std::vector<estimators::ImageInput> images = survey_images(a->images, a->images_csv, false, frame);
      const bool is_colmap = colmap->parsed(), is_bundler = bundler->parsed(), is_metashape = metashape->parsed();
      OpenSfmModel sfm;
      MetashapeModel ms;
      std::vector<estimators::MetashapeMark> marks;
      estimators::Reconstruction rec = is_colmap      ? estimators::reconstruction_from_colmap(a->model, images, frame)
                                       : is_bundler   ? estimators::reconstruction_from_bundler(a->bundle, a->list, images, frame)
                                       : is_metashape ? estimators::reconstruction_from_metashape(a->metashape_xml, images, frame, &ms, &marks)
                                                      : estimators::reconstruction_from_opensfm(a->opensfm_json, a->tracks, images, frame, &sfm);
      if (is_metashape && !a->to.empty()) estimators::apply_metashape_chunk_transform(rec, ms, frame_option(a->to, "--to"), a->metashape_xml);
      // The images must be the camera's size (the model's intrinsics fit them).
      const auto& first = rec.images[static_cast<std::size_t>(rec.components.front().images.front())];
      const cv::Mat im = cv::imread(first.path.string(), cv::IMREAD_GRAYSCALE);
      if (im.empty()) throw InputError({first.path.string()}, "not an image OpenCV can read");
      if (im.cols != rec.camera.width_px || im.rows != rec.camera.height_px)
        throw InputError({first.path.string()}, fmt::format("the image is {} x {} px, the model's camera {} x {} px", im.cols, im.rows,
                                                            rec.camera.width_px, rec.camera.height_px));
      std::pair<std::string, std::size_t> targets;
      // The predictions ride on the similarity onto the GNSS positions: no wider search than the target.
      if (!a->targets.empty()) {
        targets = measure_targets_csv(a->targets, a->target_diameter_m, 0.0, rec);
      } else if (!marks.empty()) {
        // Metashape's markers as pitlab's target observations (core/gcp_io's targets.csv columns).
        targets.first = "# source: Agisoft Metashape's marker projections\n# pixels: centre\nid,image,x_px,y_px\n";
        for (const auto& mk : marks) targets.first += fmt::format("{},{},{:.4f},{:.4f}\n", mk.marker, mk.image, mk.pixel.x(), mk.pixel.y());
        targets.second = marks.size();
      }
      std::optional<PointCloud> fused;  // read before anything is written
      if (!a->fused.empty()) {
        fused = read_cloud(a->fused);
        if (fused->empty()) throw InputError({a->fused}, "no points");
        fused->frame = Frame{};  // the model's arbitrary frame
      }
      auto files = estimators::write_reconstruction(out, rec);
      // The record says where the model came from (the study's report names the method from it).
      json rj = read_json(out / "reconstruction.json");
      if (is_colmap)
        rj["imported_from"] = {{"tool", "COLMAP"}, {"model", fs::absolute(a->model).string()},
                               {"cameras_txt_fnv1a64", hash_of(fs::path(a->model) / "cameras.txt")},
                               {"images_txt_fnv1a64", hash_of(fs::path(a->model) / "images.txt")}};
      else if (is_metashape)
        rj["imported_from"] = {{"tool", "Agisoft Metashape"}, {"model", fs::absolute(a->metashape_xml).string()},
                               {"cameras_xml_fnv1a64", hash_of(a->metashape_xml)}, {"markers", ms.markers.size()}, {"marker_projections", marks.size()},
                               {"chunk_to_world", {{"rotation", {ms.rotation(0, 0), ms.rotation(0, 1), ms.rotation(0, 2), ms.rotation(1, 0), ms.rotation(1, 1),
                                                                 ms.rotation(1, 2), ms.rotation(2, 0), ms.rotation(2, 1), ms.rotation(2, 2)}},
                                                   {"translation", {ms.translation.x(), ms.translation.y(), ms.translation.z()}},
                                                   {"scale", ms.scale}, {"reference", ms.reference}}},
                               {"note", a->to.empty() ? "poses in the chunk's coordinates; pitlab georeferences them from the GCPs (targets.csv: Metashape's markers)"
                                                      : "poses moved by the chunk's transform (Metashape's georeferencing) into " + rec.positions_frame.to_string()}};
      else if (!is_bundler) {
        rj["imported_from"] = {{"tool", "OpenSfM"}, {"model", fs::absolute(a->opensfm_json).string()}, {"reconstruction_json_fnv1a64", hash_of(a->opensfm_json)},
                               {"reconstructions_in_file", sfm.reconstructions}, {"observations", sfm.observations.size()}};
        if (!a->tracks.empty()) rj["imported_from"]["tracks"] = fs::absolute(a->tracks).string(), rj["imported_from"]["tracks_fnv1a64"] = hash_of(a->tracks);
        if (sfm.reference)
          rj["imported_from"]["reference_lla"] = {{"frame", Frame::enu(*sfm.reference).to_string()},
                                                  {"note", "OpenSfM's topocentric frame; pitlab georeferences the model again with the GCPs"}};
      } else
        rj["imported_from"] = {{"tool", "Bundler"}, {"model", fs::absolute(a->bundle).string()}, {"bundle_out_fnv1a64", hash_of(a->bundle)},
                               {"list", fs::absolute(a->list).string()}, {"list_fnv1a64", hash_of(a->list)},
                               {"convention", "bundle.out v0.3: image positions from the geometric centre, y up; cameras look down -z"}};
      if (fused) rj["imported_from"]["fused"] = {{"source", fs::absolute(a->fused).string()}, {"source_fnv1a64", hash_of(a->fused)}, {"points", fused->size()}};
      write_text_atomically(out / "reconstruction.json", rj.dump(1) + "\n");
      if (!targets.first.empty()) {
        write_text_atomically(out / "targets.csv", targets.first);
        files.push_back(out / "targets.csv");
      }
      if (fused) {
        write_cloud(out / "fused.ply", *fused);
        files.push_back(out / "fused.ply");
      }
      const auto& m = rec.components.front().model;
      fmt::print("{}:  {} of {} images registered, {} points, reprojection RMSE {:.3f} px (pitlab's camera model), frame {}\n",
                 is_colmap ? "colmap" : is_bundler ? "bundler" : is_metashape ? "metashape" : "opensfm", m.registered(), rec.images.size(), m.points.size(), m.reprojection_rmse_px,
                 m.georeferenced ? rec.positions_frame.to_string() : "arbitrary");
      if (!a->targets.empty()) fmt::print("targets: {} target observations measured\n", targets.second);
      if (a->targets.empty() && !marks.empty()) fmt::print("targets: {} marker projections of Metashape's in targets.csv\n", marks.size());
      fmt::print("wrote:   {}\n", files.front().string());
      for (std::size_t k = 1; k < files.size(); ++k) fmt::print("         {}\n", files[k].string());
      return 0;
    }
    const std::optional<Frame> to = a->to.empty() ? std::nullopt : std::optional(frame_option(a->to, "--to"));
    if (odm->parsed()) {
      const fs::path project(a->project);
      const OdmFrame f = read_odm_coords(project / "odm_georeferencing/coords.txt");
      const fs::path src = a->cloud.empty() ? project / "odm_filterpoints/point_cloud.ply" : fs::path(a->cloud);
      if (!fs::exists(src)) throw InputError({src.string()}, "missing: the ODM point cloud (give it with --cloud)");
      CloudReadOptions ro;
      ro.default_frame = f.frame;
      PointCloud c = read_cloud(src, ro);
      if (c.empty()) throw InputError({src.string()}, "no points");
      const bool absolute = a->coordinates == "absolute" || (a->coordinates == "auto" && std::abs(c.positions.front().x()) > 1e5);
      if (!absolute)
        for (auto& p : c.positions) p.head<2>() += f.offset;
      c.frame = f.frame;
      if (to) convert_cloud(c, *to, src.string());
      write_import(out, c, {{"tool", "OpenDroneMap"}, {"source", fs::absolute(src).string()}, {"source_fnv1a64", hash_of(src)},
                            {"source_frame", f.frame.to_string()}, {"offset_m", {f.offset.x(), f.offset.y()}}, {"offset_added", !absolute}});
      return 0;
    }
    CloudReadOptions ro;
    const std::optional<Frame> stated = a->frame.empty() ? std::nullopt : std::optional(frame_option(a->frame, "--frame"));
    if (stated) ro.default_frame = *stated;
    PointCloud c = read_cloud(a->cloud, ro);
    if (stated && c.frame.kind() == FrameKind::Unknown) c.frame = *stated;  // the file says "unknown"
    if (stated && c.frame != *stated)
      throw InputError({a->cloud}, fmt::format("the file says its frame is {}, --frame says {}", c.frame.to_string(), stated->to_string()));
    if (c.frame.kind() == FrameKind::Unknown)
      throw InputError({a->cloud}, "the cloud names no frame: state it with --frame (e.g. --frame 'ENU(47.4979,19.0402,110)' or UTM34N)");
    const std::string source_frame = c.frame.to_string();
    if (to) convert_cloud(c, *to, a->cloud);
    write_import(out, c, {{"tool", "file"}, {"source", fs::absolute(a->cloud).string()}, {"source_fnv1a64", hash_of(a->cloud)},
                          {"source_frame", source_frame}});
    return 0;
  };
}

}  // namespace pitlab::cli
