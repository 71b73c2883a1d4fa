// pitlab georef RECON_DIR --gcps GCPS.csv [--targets T.csv | --marks gcp_list.txt] [--method helmert|gcp-ba] -o DIR:
// georeferencing of a sparse reconstruction with surveyed targets (estimators/georef.hpp), the
// control points' fit and the check points' accuracy (validation/accuracy.hpp).
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <map>
#include <set>
#include <memory>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "command.hpp"
#include "pitlab/core/cloud_io.hpp"
#include "pitlab/core/atomic_file.hpp"
#include "pitlab/core/config.hpp"
#include "pitlab/core/csv.hpp"
#include "pitlab/core/error.hpp"
#include "pitlab/core/gcp_io.hpp"
#include "pitlab/core/text.hpp"
#include "pitlab/estimators/georef.hpp"
#include "pitlab/estimators/model_io.hpp"
#include "pitlab/validation/accuracy.hpp"

namespace pitlab::cli {
namespace fs = std::filesystem;
using json = nlohmann::json;
namespace {

// Image observations of the targets ("marks"), with the reconstruction's images: `all` (every
// input image, reconstruction.json) tells a typo from an image SfM left out.
struct MarkImages {
  std::map<std::string, int> registered;  // model image name -> index
  std::set<std::string> all;              // empty: not recorded (every unknown name is refused)
};
int image_index(const MarkImages& images, const std::string& name, const Location& where, std::size_t& unregistered) {
  if (const auto it = images.registered.find(name); it != images.registered.end()) return it->second;
  if (images.all.count(name)) return ++unregistered, -1;  // an input image SfM did not register: its marks cannot count
  throw InputError(where, fmt::format("image '{}' is not one of the reconstruction's images", name));
}

// targets.csv of `pitlab reconstruct --targets` (or a user's marks in that form): columns by name,
// id, image, x_px, y_px (others ignored), pixels with the first pixel's centre at (0, 0) (OpenCV),
// or its corner with a "# pixels: corner" comment.
std::vector<estimators::TargetObservation> read_target_observations(const fs::path& path, const MarkImages& images, std::size_t& unregistered) {
  CsvReader csv(path, ',');
  if (!csv.next()) throw InputError({path.string()}, "empty target observation file (expected a header id,image,x_px,y_px)");
  auto col = header_columns(csv, {"id", "image", "x_px", "y_px"});
  const std::size_t columns = csv.fields().size();
  const std::string pixels = comment_value(csv.comments(), "pixels");
  if (!pixels.empty() && pixels != "centre" && pixels != "corner")
    throw InputError({path.string(), 0, 0, "comment 'pixels'"}, fmt::format("'{}': expected centre (OpenCV's) or corner (the first pixel's corner at 0, 0)", pixels));
  const double shift = pixels == "corner" ? -0.5 : 0.0;
  std::vector<estimators::TargetObservation> out;
  while (csv.next()) {
    const auto& f = csv.fields();
    if (f.size() != columns) throw InputError(csv.where(0), fmt::format("expected {} fields, found {}", columns, f.size()));
    const int index = image_index(images, std::string(f[col.at("image")]), csv.where(col.at("image"), "column 'image'"), unregistered);
    estimators::TargetObservation o;
    o.id = std::string(f[col.at("id")]);
    if (o.id.empty()) throw InputError(csv.where(col.at("id"), "column 'id'"), "empty target id");
    o.pixel = Eigen::Vector2d(csv.number(col.at("x_px"), "x_px"), csv.number(col.at("y_px"), "y_px")) + Eigen::Vector2d::Constant(shift);
    if (!o.pixel.allFinite()) throw InputError(csv.where(col.at("x_px")), "non-finite pixel");
    if (index < 0) continue;
    o.image = index;
    out.push_back(o);
  }
  return out;
}

// OpenDroneMap's gcp_list.txt: a CRS line, then per mark "geo_x geo_y geo_z im_x im_y image gcp_name"
// (whitespace separated), pixels with the image's top-left corner at (0, 0) (ODM's and OpenSfM's
// convention: pitlab's + 0.5). The geo coordinates are not used: the GCPs' come from --gcps, matched
// by name.
std::vector<estimators::TargetObservation> read_odm_marks(const fs::path& path, const MarkImages& images, std::size_t& unregistered) {
  CsvReader csv(path, 0);
  if (!csv.next()) throw InputError({path.string()}, "empty gcp_list.txt (expected a CRS line, then one mark per line)");
  std::vector<estimators::TargetObservation> out;
  while (csv.next()) {
    const auto& f = csv.fields();
    if (f.size() < 7)
      throw InputError(csv.where(0), fmt::format("expected 'geo_x geo_y geo_z im_x im_y image gcp_name', found {} fields (pitlab matches marks to "
                                                 "--gcps by the GCP's name, the 7th)",
                                                 f.size()));
    for (std::size_t k = 0; k < 3; ++k) (void)csv.number(k, "geo");
    estimators::TargetObservation o;
    o.pixel = Eigen::Vector2d(csv.number(3, "im_x"), csv.number(4, "im_y")) - Eigen::Vector2d::Constant(0.5);
    if (!o.pixel.allFinite()) throw InputError(csv.where(3), "non-finite pixel");
    o.id = std::string(f[6]);
    const int index = image_index(images, std::string(f[5]), csv.where(5, "image"), unregistered);
    if (index < 0) continue;
    o.image = index;
    out.push_back(o);
  }
  return out;
}

json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

Runner add_georef(CLI::App& app) {
  auto* sub = app.add_subcommand("georef", "georeference a sparse reconstruction with GCPs (Helmert after SfM, or GCP-constrained BA)");
  struct Args {
    std::string recon, gcps, targets, marks, out, method = "helmert", convention = "position-vector", image_sigma = "1";
    double gsd_m = 0.0, gnss_h = 0.05, gnss_v = 0.10;
    bool no_snoop = false, no_gnss = false;
  };
  auto a = std::make_shared<Args>();
  sub->add_option("RECON_DIR", a->recon, "output folder of pitlab reconstruct (colmap/, targets.csv)")->required();
  sub->add_option("--gcps", a->gcps, "surveyed GCP and check-point CSV (any frame: ENU, UTM, WGS84, ECEF)")->required();
  auto* targets = sub->add_option("--targets", a->targets,
                                  "target observations, CSV id,image,x_px,y_px (default RECON_DIR/targets.csv; pixels: the first pixel's centre at 0, 0, "
                                  "or a '# pixels: corner' comment)");
  sub->add_option("--marks", a->marks, "instead: OpenDroneMap's gcp_list.txt of marks (pixels from the image's corner), matched to --gcps by name")
      ->excludes(targets);
  sub->add_option("--method", a->method, "helmert: 7-parameter fit after SfM (seed 001); gcp-ba: GCPs inside the bundle adjustment")
      ->check(CLI::IsMember({"helmert", "gcp-ba"}));
  sub->add_option("--convention", a->convention, "rotation sign convention of the reported angles")
      ->check(CLI::IsMember({"position-vector", "coordinate-frame"}));
  sub->add_flag("--no-snoop", a->no_snoop, "keep every control point (no Baarda data snooping)");
  sub->add_flag("--no-gnss", a->no_gnss, "gcp-ba: leave the images' GNSS positions out of the adjustment");
  auto* gh = sub->add_option("--gnss-sigma-h", a->gnss_h,
                             "gcp-ba: horizontal sigma of the GNSS positions, m (default: the prior reconstruct used, recorded in "
                             "reconstruction.json; else 0.05)")
                 ->check(CLI::PositiveNumber);
  auto* gv = sub->add_option("--gnss-sigma-v", a->gnss_v, "gcp-ba: vertical sigma of the GNSS positions, m (default: reconstruct's prior; else 0.10)")
                 ->check(CLI::PositiveNumber);
  sub->add_option("--image-sigma", a->image_sigma,
                  "gcp-ba: the image coordinates' sigma, px, that weighs them against the priors (1: Metashape's default tie-point "
                  "accuracy), or auto: adjust again at the first adjustment's a-posteriori sigma")
      ->capture_default_str();
  sub->add_option("--gsd-m", a->gsd_m, "ground sample distance, to state the accuracy in GSD")->check(CLI::PositiveNumber);
  sub->add_option("-o,--output", a->out, "output directory")->required();
  return [a, gh, gv]() {
    const fs::path recon(a->recon), out(a->out);
    std::vector<std::string> names;
    estimators::BundleProblem model = estimators::bundle_problem_of(recon / "colmap", names);
    // The reconstruction's record: image paths (for colours) and GNSS positions with their frame.
    const json rj = fs::exists(recon / "reconstruction.json") ? read_json(recon / "reconstruction.json") : json();
    MarkImages images;
    for (std::size_t i = 0; i < names.size(); ++i) images.registered[names[i]] = static_cast<int>(i);
    if (rj.is_object() && rj.contains("images"))
      for (const auto& e : rj["images"])
        if (e.contains("name")) images.all.insert(e["name"].get<std::string>());
    std::size_t unregistered = 0;
    const fs::path marks_file = !a->marks.empty() ? fs::path(a->marks) : a->targets.empty() ? recon / "targets.csv" : fs::path(a->targets);
    const auto obs = !a->marks.empty() ? read_odm_marks(marks_file, images, unregistered) : read_target_observations(marks_file, images, unregistered);
    if (unregistered > 0) spdlog::warn("{}: {} marks in images the reconstruction did not register, not used", marks_file.string(), unregistered);
    GcpSet gcps = read_gcp_csv(a->gcps);
    const Frame gcps_frame_as_read = gcps.frame;
    for (const auto& ob : obs)
      if (!gcps.find(ob.id)) throw InputError({marks_file.string()}, fmt::format("a mark names target '{}', which {} does not hold", ob.id, a->gcps));
    // Work in a local ENU frame with float64 (large UTM or ECEF numbers lose precision in a
    // model's float32 tools and make the similarity ill-conditioned): the GCPs' own ENU frame,
    // or one at the first GCP.
    Frame work = gcps.frame;
    if (gcps.frame.is_georeferenced() && gcps.frame.kind() != FrameKind::LocalEnu) {
      const Eigen::Vector3d g = FrameConverter(gcps.frame, Frame::wgs84())(gcps.points.front().position);
      work = Frame::enu({g.y(), g.x(), g.z()});
    }
    const FrameConverter to_work(gcps.frame, work);
    for (auto& g : gcps.points) g.position = to_work(g.position);
    gcps.frame = work;

    std::map<std::string, fs::path> path_of;
    std::map<std::string, Eigen::Vector3d> position_of;
    if (rj.is_object() && rj.contains("images"))
      for (const auto& e : rj["images"]) {
        if (!e.contains("name")) continue;
        const std::string n = e["name"].get<std::string>();
        if (e.contains("path")) path_of[n] = e["path"].get<std::string>();
        if (e.contains("position_m")) position_of[n] = {e["position_m"][0].get<double>(), e["position_m"][1].get<double>(), e["position_m"][2].get<double>()};
      }

    estimators::GeorefOptions o;
    o.method = a->method == "gcp-ba" ? estimators::GeorefMethod::GcpBundle : estimators::GeorefMethod::Helmert;
    // GCP-BA: the GNSS positions (in the reconstruction's `positions_frame`, taken into the work
    // frame) join as camera-centre priors, as Metashape combines camera and marker accuracy.
    const std::string positions_frame = rj.is_object() ? rj.value("positions_frame", "") : "";
    // The positions weighed as reconstruct weighed them, unless told otherwise.
    if (rj.is_object() && rj.contains("prior_sigma_m") && rj["prior_sigma_m"].is_array() && rj["prior_sigma_m"].size() == 3) {
      if (gh->count() == 0) a->gnss_h = rj["prior_sigma_m"][0].get<double>();
      if (gv->count() == 0) a->gnss_v = rj["prior_sigma_m"][2].get<double>();
    }
    std::size_t gnss_priors = 0;
    if (o.method == estimators::GeorefMethod::GcpBundle && !a->no_gnss && !positions_frame.empty()) {
      // The positions in the work frame: converted where both frames are tied to the earth; a
      // site grid (LOCAL) relates to no other frame, so positions and GCPs must share it.
      const Frame pf = Frame::parse(positions_frame, Location{(recon / "reconstruction.json").string(), 0, 0, "positions_frame"});
      if (pf.is_named() && !(pf == work) && !(pf.is_georeferenced() && work.is_georeferenced()))
        throw InputError({a->gcps}, fmt::format("the GCPs are in {} but the images' positions in {} (reconstruction.json): a local grid "
                                                "relates to no other frame; give both in one frame, or --no-gnss",
                                                gcps_frame_as_read.to_string(), pf.to_string()));
      if (pf.is_named()) {
        const FrameConverter to_work_frame(pf, work);
        for (std::size_t i = 0; i < names.size(); ++i)
          if (const auto it = position_of.find(names[i]); it != position_of.end())
            o.centre_priors.push_back({static_cast<int>(i), to_work_frame(it->second), {a->gnss_h, a->gnss_h, a->gnss_v}}), ++gnss_priors;
      }
    }
    o.snoop = !a->no_snoop;
    if (a->image_sigma == "auto") {
      o.reweight_images = true;
    } else {
      const auto v = parse_double(a->image_sigma);
      if (!v || !(*v > 0) || !std::isfinite(*v)) throw InputError({"--image-sigma"}, fmt::format("'{}': expected auto or a sigma > 0 in pixels", a->image_sigma));
      o.bundle.image_sigma_px = *v;
    }
    o.helmert.convention = a->convention == "coordinate-frame" ? estimators::RotationConvention::CoordinateFrame
                                                               : estimators::RotationConvention::PositionVector;
    const estimators::GeorefResult r = estimators::georeference(model, gcps, obs, o);

    // Outputs: the estimated targets as GCP files (work frame, WGS84, UTM) for `pitlab accuracy`,
    // georef.json, and the georeferenced model.
    GcpSet est;
    est.frame = work;
    for (const auto& t : r.targets) {
      const Gcp* s = gcps.find(t.id);
      est.points.push_back({t.id, t.role, t.estimated, s ? s->sigma_m : Eigen::Vector3d::Zero()});
    }
    std::vector<fs::path> files{out / "targets_estimated.csv"};
    write_gcp_csv(files[0], est);
    if (work.is_georeferenced())
      for (const auto& [f, name] : {std::pair{Frame::wgs84(), "targets_estimated_wgs84.csv"},
                                    std::pair{Frame::utm_for(work.anchor()), "targets_estimated_utm.csv"}}) {
        GcpSet c = est;
        const FrameConverter conv(work, f);
        for (auto& g : c.points) g.position = conv(g.position);
        c.frame = f;
        files.push_back(out / name);
        write_gcp_csv(files.back(), c);
      }

    json j;
    j["schema"] = "pitlab.georef";
    j["schema_version"] = 1;
    j["method"] = estimators::to_string(r.method);
    j["gnss_priors"] = gnss_priors;
    if (gnss_priors) j["gnss_sigma_m"] = {a->gnss_h, a->gnss_h, a->gnss_v};
    j["frame"] = work.to_string();
    const auto& p = r.helmert.parameters;
    const Eigen::Matrix3d& R = r.helmert.dst_from_src.rotation;  // exact; the EPSG angles are its small-angle part
    j["helmert"] = {{"model_to_frame", "dst = s R src + t (src: the reconstruction's frame)"},
                    {"convention", estimators::to_string(p.convention)},
                    {"translation_m", vec(p.translation_m)},
                    {"rotation_arcsec", vec(p.rotation_arcsec)},
                    {"scale_ppm", p.scale_ppm},
                    {"scale", r.helmert.dst_from_src.scale},
                    {"rotation_matrix", std::vector<double>{R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2)}},
                    {"sigmas", std::vector<double>(r.helmert.sigmas.data(), r.helmert.sigmas.data() + 7)},
                    {"sigma0_squared", r.helmert.sigma0_squared},
                    {"redundancy", r.helmert.redundancy},
                    {"rejected", r.rejected}};
    j["unobserved"] = r.unobserved;
    std::vector<std::string> used;
    for (const auto& t : r.targets)
      if (t.role == GcpRole::Control && t.used) used.push_back(t.id);
    const auto control_datum = datum_sigma(gcps, &used);
    if (r.datum) {
      // GCP-BA: the adjustment's own covariance of the block's datum, which holds the GNSS camera
      // priors' share (with RTK positions it is several times smaller than the control's alone).
      const auto& d = *r.datum;
      const Eigen::Vector3d sigma_t = d.covariance.diagonal().segment<3>(3).cwiseSqrt();
      j["datum_sigma_m"] = vec(sigma_t);
      j["datum_sigma_definition"] =
          "the adjusted block's datum translation, 1-sigma per axis at its tie points' centroid: the bundle adjustment's covariance of the "
          "similarity of its points' errors (estimators/bundle.hpp datum_covariance; GCP and GNSS priors at their stated sigmas, image "
          "coordinates at their a-posteriori sigma)";
      std::vector<std::vector<double>> cov(7, std::vector<double>(7));
      for (int row = 0; row < 7; ++row)
        for (int col = 0; col < 7; ++col) cov[static_cast<std::size_t>(row)][static_cast<std::size_t>(col)] = d.covariance(row, col);
      j["datum"] = {{"parameters", {"omega_x_rad", "omega_y_rad", "omega_z_rad", "t_x_m", "t_y_m", "t_z_m", "ln_scale"}},
                    {"convention", "position vector: dX = omega x (X - centre) + t + ln_scale (X - centre), the block's error in the work frame"},
                    {"centre_m", vec(d.centre_m)},
                    {"covariance", cov},
                    {"sigma_scale_ppm", 1e6 * std::sqrt(d.covariance(6, 6))},
                    {"image_sigma_px", d.image_sigma_px},
                    {"adjusted_with_image_sigma_px", r.image_sigma_px},
                    {"points", d.points},
                    {"observations", d.observations}};
      if (control_datum) j["control_datum_sigma_m"] = vec(*control_datum);
      fmt::print("datum:   1-sigma {:.4f} / {:.4f} / {:.4f} m, scale {:.1f} ppm (the adjustment's covariance, images weighted at {:.3f} px, "
                 "a-posteriori {:.3f} px; the control alone: {})\n",
                 sigma_t.x(), sigma_t.y(), sigma_t.z(), 1e6 * std::sqrt(d.covariance(6, 6)), r.image_sigma_px, d.image_sigma_px,
                 control_datum ? fmt::format("{:.4f} / {:.4f} / {:.4f} m", control_datum->x(), control_datum->y(), control_datum->z())
                               : std::string("no sigmas stated"));
    } else if (control_datum) {
      j["datum_sigma_m"] = vec(*control_datum);
      j["datum_sigma_definition"] = "the datum translation's 1-sigma from the used control points' survey sigmas, (sum 1/sigma^2)^-1/2 per axis (core/gcp.hpp)";
    }
    json targets = json::array();
    std::vector<Eigen::Vector3d> control_errors, check_errors;
    for (const auto& t : r.targets) {
      const Eigen::Vector3d e = t.estimated - t.surveyed;
      targets.push_back({{"id", t.id}, {"role", to_string(t.role)}, {"used", t.used}, {"views", t.views},
                         {"reprojection_rmse_px", t.reprojection_rmse_px}, {"estimated_m", vec(t.estimated)},
                         {"surveyed_m", vec(t.surveyed)}, {"error_m", vec(e)}});
      (t.role == GcpRole::Check ? check_errors : control_errors).push_back(e);
    }
    j["targets"] = targets;
    validation::AccuracyOptions ao;
    if (a->gsd_m > 0) ao.gsd_m = a->gsd_m;
    fmt::print("method:  {} ({} control points used, {} rejected{}{})\n", estimators::to_string(r.method),
               std::count_if(r.targets.begin(), r.targets.end(), [](const auto& t) { return t.used; }), r.rejected.size(),
               r.rejected.empty() ? "" : ": " + fmt::format("{}", fmt::join(r.rejected, ", ")),
               gnss_priors ? fmt::format("; {} GNSS camera positions as priors, sigma {} / {} m", gnss_priors, a->gnss_h, a->gnss_v) : "");
    if (!r.unobserved.empty())
      fmt::print("warning: {} surveyed target(s) seen in fewer than {} images, not used: {}\n", r.unobserved.size(), o.min_views,
                 fmt::join(r.unobserved, ", "));
    fmt::print("helmert: scale {:.6f}, sigma0^2 {:.3f}, redundancy {}\n", r.helmert.dst_from_src.scale, r.helmert.sigma0_squared,
               r.helmert.redundancy);
    // The control points' layout limits either method; the Helmert's own fit matters only when it is the result.
    if (const std::string w = estimators::helmert_geometry_warning(r.helmert); !w.empty()) spdlog::warn("control points: {}", w);
    for (const auto& [label, errors] : {std::pair{"control", &control_errors}, std::pair{"check", &check_errors}}) {
      if (errors->empty()) continue;
      const auto rep = validation::accuracy_of(*errors, ao);
      j[std::string(label) + "_accuracy"] = {{"n", rep.n}, {"rmse_x_m", rep.x.rmse}, {"rmse_y_m", rep.y.rmse}, {"rmse_z_m", rep.z.rmse},
                                             {"rmse_h_m", rep.rmse_h}, {"rmse_3d_m", rep.rmse_3d}};
      fmt::print("{:8} {} points: RMSE_H {:.4f} m, RMSE_V {:.4f} m{}\n", std::string(label) + ":", rep.n, rep.rmse_h, rep.z.rmse,
                 rep.rmse_h_per_gsd ? fmt::format(" ({:.2f} / {:.2f} GSD)", *rep.rmse_h_per_gsd, *rep.rmse_v_per_gsd) : "");
    }
    if (check_errors.empty()) fmt::print("check:   no check point observed: no accuracy can be stated\n");
    write_text_atomically(out / "georef.json", j.dump(1) + "\n");
    files.insert(files.begin(), out / "georef.json");

    // The georeferenced model, in the same formats as the reconstruction.
    estimators::Reconstruction rec;
    rec.positions_frame = work;
    rec.camera = r.model.camera;
    estimators::Component c;
    c.model.camera = r.model.camera;
    c.model.points = r.model.points;
    c.model.observations = r.model.observations;
    c.model.georeferenced = true;
    for (std::size_t i = 0; i < names.size(); ++i) {
      rec.images.push_back({path_of.count(names[i]) ? path_of[names[i]] : fs::path(), names[i], std::nullopt});
      rec.features.push_back(0);
      c.model.poses.push_back(r.model.poses[i]);
      c.images.push_back(static_cast<int>(i));
    }
    rec.components.push_back(std::move(c));
    for (const auto& f : estimators::write_reconstruction(out / "model", rec)) files.push_back(f);
    // A dense cloud that came with the model (pitlab import colmap --fused), moved the same way:
    // by the least-squares similarity of the model's camera centres onto the georeferenced ones,
    // which is the Helmert for the helmert method and the mean motion of the adjusted block for
    // gcp-ba (whose own refinement of the shape a rigid cloud cannot follow).
    if (fs::exists(recon / "fused.ply")) {
      std::vector<estimators::PointPair> centres;
      for (std::size_t i = 0; i < names.size(); ++i) centres.push_back({names[i], model.poses[i].centre, r.model.poses[i].centre});
      const Similarity3 moved = estimators::estimate_helmert(centres).dst_from_src;
      PointCloud fused = read_cloud(recon / "fused.ply");
      for (auto& p : fused.positions) p = moved * p;
      for (auto& nrm : fused.normals) nrm = (moved.rotation * nrm.cast<double>()).normalized().cast<float>();
      fused.frame = work;
      write_cloud(out / "model/fused.ply", fused);
      files.push_back(out / "model/fused.ply");
      fmt::print("fused:   {} points moved by the camera centres' similarity (scale {:.6f})\n", fused.size(), moved.scale);
    }
    fmt::print("wrote:   {}\n", files.front().string());
    for (std::size_t k = 1; k < files.size(); ++k) fmt::print("         {}\n", files[k].string());
    return 0;
  };
}

}  // namespace pitlab::cli
