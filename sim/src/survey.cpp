#include "pitlab/sim/survey.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <opencv2/imgcodecs.hpp>

#include <optional>
#include <random>
#include <thread>

#include "pitlab/core/utc.hpp"
#include "pitlab/core/gcp_io.hpp"
#include "pitlab/core/version.hpp"

#include "pitlab/core/atomic_file.hpp"
#include "pitlab/core/cloud_io.hpp"
#include "pitlab/core/config.hpp"
#include "pitlab/core/rng.hpp"

namespace pitlab::sim {
namespace fs = std::filesystem;
using nlohmann::json;

FlightSpec load_flight(const fs::path& path) {
  const ConfigNode root = ConfigNode::load(path);
  FlightSpec f;
  f.file = path.string();
  f.yaml = root.yaml();
  f.name = root.require<std::string>("name");
  f.seed = root.get<std::uint64_t>("seed", 1);
  f.camera = parse_camera(root.require_child("camera"));
  f.plan = parse_plan(root.require_child("plan"));
  if (auto g = root.child("gnss")) f.gnss = parse_gnss(*g);
  f.attitude_sigma_deg = root.get("attitude_sigma_deg", f.attitude_sigma_deg, Range::closed(0, 10));
  if (auto s = root.child("gcp_survey")) f.survey = parse_survey(*s);
  f.marking_sigma_px = root.get("marking_sigma_px", f.marking_sigma_px, Range::closed(0, 50));
  if (auto r = root.child("render")) {
    f.render.antialias = r->get("antialias", f.render.antialias, Range::closed(-1, 3));
    f.render.antialias_depth = r->get("antialias_depth", f.render.antialias_depth, Range::closed(1, 9));
    f.render.jobs = r->get("jobs", f.render.jobs, Range::closed(0, 1024));
    r->finish();
  }
  if (auto e = root.child("effects")) f.effects = parse_effects(*e);
  f.start_utc = root.get<std::string>("start_utc", f.start_utc);
  try {
    (void)parse_utc(f.start_utc);  // EXIF times and the sun's path: a time that is not one is refused here, not rendered
  } catch (const std::invalid_argument& e) {
    throw root.error_at("start_utc", e.what());
  }
  if (auto r = root.child("raycast")) {
    f.raycast.spacing_px = r->get("spacing_px", f.raycast.spacing_px, Range::closed(0.25, 1000));
    f.raycast.matching_sigma_px = r->get("matching_sigma_px", f.raycast.matching_sigma_px, Range::closed(0, 100));
    f.raycast.min_views = r->get("min_views", f.raycast.min_views, Range::closed(2, 1000));
    r->finish();
  }
  f.raycast.survey = f.survey;
  f.raycast.seed = f.seed;
  root.finish();
  return f;
}

std::vector<Observation> observe_targets(const FlightPlan& plan, const GcpSet& truth, const RayCaster& ground, bool distorted,
                                         double sigma_px, std::uint64_t seed, double rolling_shutter_px) {
  Rng rng = make_rng(seed, "marking");
  std::normal_distribution<double> unit(0.0, 1.0);
  Camera cam = plan.camera;
  if (!distorted) cam.distortion = {};
  std::vector<Observation> out;
  for (const Shot& s : plan.shots)
    for (const Gcp& g : truth.points) {
      auto px = cam.project(s.pose.cam_from_world_point(g.position));
      // The rolling shutter's row: y = y0 + s (y / H - 1/2), solved for y (images.hpp).
      if (px) px->y() = (px->y() - rolling_shutter_px / 2) / (1.0 - rolling_shutter_px / cam.height_px);
      if (!px || !cam.in_image(*px) || !ground.visible(s.pose.centre, g.position, 0.05)) continue;
      const double ny = unit(rng), nx = unit(rng);  // in this order: core/rng.hpp
      out.push_back({g.id, s.name, *px + sigma_px * Eigen::Vector2d(nx, ny)});
    }
  return out;
}

void write_images_csv(const fs::path& path, const FlightPlan& plan, const std::vector<Telemetry>& t, const Frame& enu) {
  const LocalEnu local(enu.anchor());
  std::string out = fmt::format("# frame: {}\n# logged GNSS positions (noisy) and IMU attitude; truth in truth/poses.json\n"
                                "name,time_s,lat_deg,lon_deg,h_m,x_m,y_m,z_m,yaw_deg,pitch_deg,roll_deg\n",
                                enu.to_string());
  for (std::size_t i = 0; i < plan.shots.size(); ++i) {
    const Geodetic g = local.geodetic_from_enu(t[i].position);
    out += fmt::format("{},{:.3f},{:.9f},{:.9f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f}\n", plan.shots[i].name,
                       plan.shots[i].time_s, g.lat_deg, g.lon_deg, g.h_m, t[i].position.x(), t[i].position.y(), t[i].position.z(),
                       t[i].yaw_deg, t[i].pitch_deg, t[i].roll_deg);
  }
  write_text_atomically(path, out);
}

void write_true_poses(const fs::path& path, const FlightPlan& plan, const Frame& enu) {
  const Camera& c = plan.camera;
  json j;
  j["schema"] = "pitlab.true_poses";
  j["schema_version"] = 1;
  j["frame"] = enu.to_string();
  j["camera"] = {{"model", c.model},     {"width_px", c.width_px}, {"height_px", c.height_px}, {"fx_px", c.fx_px},
                 {"fy_px", c.fy_px},     {"cx_px", c.cx_px},       {"cy_px", c.cy_px},
                 {"distortion", {{"k1", c.distortion.k1}, {"k2", c.distortion.k2}, {"k3", c.distortion.k3},
                                 {"p1", c.distortion.p1}, {"p2", c.distortion.p2}}},
                 {"convention", "OpenCV: x right, y down, z forward; centre of the top-left pixel at (0, 0)"}};
  json shots = json::array();
  for (const Shot& s : plan.shots) {
    json r = json::array();
    for (int row = 0; row < 3; ++row) r.push_back({s.pose.world_from_cam(row, 0), s.pose.world_from_cam(row, 1), s.pose.world_from_cam(row, 2)});
    shots.push_back({{"name", s.name}, {"time_s", s.time_s}, {"line", s.line},
                     {"centre_m", {s.pose.centre.x(), s.pose.centre.y(), s.pose.centre.z()}}, {"world_from_cam", r},
                     {"yaw_deg", s.yaw_deg}, {"pitch_deg", s.pitch_deg}, {"roll_deg", s.roll_deg}});
  }
  j["images"] = shots;
  write_text_atomically(path, j.dump(1) + "\n");
}

void write_odm_gcp_list(const fs::path& path, const GcpSet& surveyed, GcpRole role, const std::vector<Observation>& obs,
                        const Frame& enu) {
  const Frame utm = Frame::utm_for(enu.anchor());
  const FrameConverter to_utm(enu, utm);
  std::string out = fmt::format("EPSG:{}\n", utm.epsg());
  for (const Observation& o : obs) {
    const Gcp* g = surveyed.find(o.target);
    if (!g || g->role != role) continue;
    const Eigen::Vector3d p = to_utm(g->position);
    // ODM's pixel coordinates put the image's top-left corner at (0, 0): OpenCV's + 0.5.
    out += fmt::format("{:.4f} {:.4f} {:.4f} {:.2f} {:.2f} {} {}\n", p.x(), p.y(), p.z(), o.pixel.x() + 0.5, o.pixel.y() + 0.5,
                       o.image, o.target);
  }
  write_text_atomically(path, out);
}

namespace {

json plan_json(const FlightPlan& p, const Coverage& c, const RayCaster& ground) {
  json shots = json::array();
  for (const Shot& s : p.shots) {
    json fp = json::array();
    for (const auto& q : footprint(s, p.camera, ground, p.datum_m)) fp.push_back({q.x(), q.y()});
    shots.push_back({{"name", s.name}, {"line", s.line}, {"time_s", s.time_s},
                     {"centre_m", {s.pose.centre.x(), s.pose.centre.y(), s.pose.centre.z()}},
                     {"yaw_deg", s.yaw_deg}, {"pitch_deg", s.pitch_deg}, {"roll_deg", s.roll_deg}, {"footprint_m", fp}});
  }
  return {{"schema", "pitlab.flight_plan"}, {"schema_version", 1},
          {"camera", {{"model", p.sensor.model}, {"focal_mm", p.sensor.focal_mm}, {"width_px", p.camera.width_px},
                      {"height_px", p.camera.height_px}, {"scale", p.scale}}},
          {"images", p.shots.size()}, {"lines", p.lines},
          {"gsd_m", p.gsd_m}, {"rendered_gsd_m", p.rendered_gsd_m}, {"swath_m", p.swath_m},
          {"footprint_along_m", p.footprint_along_m}, {"line_spacing_m", p.line_spacing_m},
          {"trigger_distance_m", p.trigger_distance_m}, {"forward_overlap", p.forward_overlap},
          {"side_overlap", p.side_overlap}, {"datum_m", p.datum_m}, {"length_m", p.length_m}, {"duration_s", p.duration_s},
          {"coverage", {{"at_least_1", c.at_least_1}, {"at_least_2", c.at_least_2}, {"at_least_3", c.at_least_3},
                        {"samples", c.samples}}},
          {"shots", shots}};
}

// "2024-09-15T08:00:00Z" + seconds as EXIF's "2024:09:15 08:00:00".
std::string exif_time(const std::string& utc, double seconds) {
  std::tm t{};
  if (std::sscanf(utc.c_str(), "%d-%d-%dT%d:%d:%d", &t.tm_year, &t.tm_mon, &t.tm_mday, &t.tm_hour, &t.tm_min, &t.tm_sec) != 6)
    return "2024:01:01 00:00:00";
  t.tm_year -= 1900, t.tm_mon -= 1;
  const std::time_t base = timegm(&t) + static_cast<std::time_t>(seconds);
  std::tm out{};
  gmtime_r(&base, &out);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y:%m:%d %H:%M:%S", &out);
  return buf;
}

}  // namespace

FlightResult run_flight(const SurveyInputs& in, const FlightSpec& spec, const fs::path& dir, FlightMode mode, const fs::path& render_cache) {
  FlightResult r;
  const RayCaster ground(*in.ground);
  const Ring& area = spec.plan.area == "mask" ? in.mask : spec.plan.area == "vertices" ? spec.plan.area_vertices : in.extent;
  r.plan = plan_flight(spec.plan, spec.camera, area, ground);
  r.coverage = coverage(r.plan, ground, 4000);
  if (!spec.plan.video.enabled && r.coverage.at_least_1 < 0.99) {
    const Location& w = spec.plan.where;
    throw InputError({w.file, w.line, w.column, "key 'plan'"},
                     fmt::format("the images cover only {:.1f} % of the area", 100 * r.coverage.at_least_1));
  }
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  r.estimated_render_s = 10e-6 * r.plan.camera.width_px * r.plan.camera.height_px * r.plan.shots.size() / cores;
  write_text_atomically(dir / "plan.json", plan_json(r.plan, r.coverage, ground).dump(1) + "\n");
  r.files.push_back(dir / "plan.json");
  if (mode == FlightMode::PlanOnly) return r;
  if (mode == FlightMode::Raycast) {
    RaycastOptions ro = spec.raycast;
    ro.control_points = static_cast<int>(in.targets.with_role(GcpRole::Control).size());
    Eigen::Vector3d offset = Eigen::Vector3d::Zero();
    const PointCloud cloud = raycast_cloud(r.plan, ground, ro, in.frame, &offset);
    write_cloud(dir / "raycast.ply", cloud);
    r.raycast_points = cloud.size();
    r.files.push_back(dir / "raycast.ply");
    // The georeferencing as the survey would report it: check points picked in the cloud against
    // their surveyed positions (the same survey draw the rendered path writes to gcps.csv).
    const GcpSet surveyed = survey_targets(in.targets, spec.survey, spec.seed);
    const auto checks = cloud_check_points(cloud, in.targets, surveyed, in.target_size_m / 2);
    nlohmann::json g;
    g["schema"] = "pitlab.georef";
    g["method"] = "raycast";
    g["frame"] = in.frame.to_string();
    g["georef_offset_m"] = {offset.x(), offset.y(), offset.z()};
    if (ro.control_points > 0) {
      // The sigma of the drawn offset itself: the survey's sigmas over sqrt(n) (raycast.hpp), which
      // is core/gcp.hpp's datum_sigma of the surveyed control (0 when the survey has no error).
      const double rn = std::sqrt(static_cast<double>(ro.control_points));
      g["datum_sigma_m"] = {ro.survey.sigma_h_m / rn, ro.survey.sigma_h_m / rn, ro.survey.sigma_v_m / rn};
      g["datum_sigma_definition"] = "the datum translation's 1-sigma from the control points' survey sigmas, (sum 1/sigma^2)^-1/2 per axis (core/gcp.hpp)";
    }
    g["check_points"] = nlohmann::json::array();
    Eigen::Vector3d ss = Eigen::Vector3d::Zero();
    for (const auto& c : checks) {
      g["check_points"].push_back({{"id", c.id}, {"error_m", {c.error.x(), c.error.y(), c.error.z()}}, {"points", c.points}});
      ss += c.error.cwiseProduct(c.error);
    }
    if (!checks.empty()) {
      const Eigen::Vector3d rmse = (ss / static_cast<double>(checks.size())).cwiseSqrt();
      g["check_accuracy"] = {{"n", checks.size()}, {"rmse_x_m", rmse.x()}, {"rmse_y_m", rmse.y()}, {"rmse_z_m", rmse.z()},
                             {"rmse_h_m", rmse.head<2>().norm()}, {"rmse_3d_m", rmse.norm()}};
    }
    write_text_atomically(dir / "georef.json", g.dump(1) + "\n");
    r.files.push_back(dir / "georef.json");
    return r;
  }

  // Render, then turn each ideal image into the camera's JPEG.
  std::vector<RenderJob> jobs;
  if (spec.effects.sun_motion && !in.sun_at) throw Error("fly: effects.sun_motion needs the scene's anchor (no sun model given)");
  for (const Shot& s : r.plan.shots) {
    RenderJob job{s.name, r.plan.camera, s.pose, dir / "render" / (fs::path(s.name).stem().string() + ".png")};
    if (in.time_varying) job.prelude += fmt::format("#declare PitlabTime = {:.3f};\n", s.time_s);
    if (spec.effects.sun_motion) {
      const Eigen::Vector3d d = in.sun_at(spec.start_utc, s.time_s);  // ENU; POV <e, u, n>
      job.prelude += fmt::format("#declare PitlabSunDirection = <{:.6f}, {:.6f}, {:.6f}>;\n", d.x(), d.z(), d.y());
    }
    jobs.push_back(job);
  }
  RenderOptions ro = spec.render;
  ro.cache_dir = render_cache.empty() ? dir / "cache" / "render" : render_cache;
  r.render = render_images(in.pov_include, jobs, ro);
  const std::vector<Telemetry> telemetry = simulate_telemetry(r.plan, spec.gnss, spec.attitude_sigma_deg, spec.seed);
  const LocalEnu local(in.frame.anchor());
  EffectOptions eo;
  eo.distortion = spec.effects.distortion;
  eo.vignetting = spec.effects.vignetting;
  eo.noise_sigma = spec.effects.noise_sigma;
  eo.motion_blur_px = spec.plan.speed_mps * spec.effects.exposure_s / r.plan.rendered_gsd_m;
  eo.rolling_shutter_px = spec.plan.speed_mps * spec.effects.readout_s / r.plan.rendered_gsd_m;
  std::optional<CloudShadows> clouds;
  if (spec.effects.cloud_shadows.cover > 0) {
    Eigen::AlignedBox2d box;
    for (const auto& p : in.extent) box.extend(p);
    clouds.emplace(spec.effects.cloud_shadows, box, r.plan.shots.empty() ? 0.0 : r.plan.shots.back().time_s, derive_seed(spec.seed, "cloud shadows"));
  }
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    const cv::Mat ideal = cv::imread(jobs[i].output_png.string(), cv::IMREAD_COLOR);
    if (ideal.empty()) throw Error(fmt::format("{}: cannot read the render", jobs[i].output_png.string()));
    const Shot& shot = r.plan.shots[i];
    if (spec.effects.gain_sigma > 0) {
      Rng g = make_rng(derive_seed(spec.seed, "gain:" + shot.name), "gain");
      eo.gain = std::max(0.1, 1.0 + spec.effects.gain_sigma * std::normal_distribution<double>(0.0, 1.0)(g));
    }
    if (clouds) eo.illumination = illumination_field(*clouds, r.plan.camera, shot.pose, shot.time_s, ground);
    const cv::Mat img = apply_effects(ideal, r.plan.camera, eo, derive_seed(spec.seed, "image:" + r.plan.shots[i].name));
    ExifInfo exif{r.plan.sensor.make, r.plan.sensor.model, r.plan.sensor.focal_mm, local.geodetic_from_enu(telemetry[i].position),
                  exif_time(spec.start_utc, r.plan.shots[i].time_s)};
    write_jpeg(dir / "images" / r.plan.shots[i].name, img, exif, spec.effects.jpeg_quality);
  }
  // Telemetry, truth and the GCP files.
  write_images_csv(dir / "images.csv", r.plan, telemetry, in.frame);
  write_true_poses(dir / "truth" / "poses.json", r.plan, in.frame);
  GcpSet truth = in.targets;
  truth.frame = in.frame;
  write_gcp_csv(dir / "truth" / "targets.csv", truth);
  const GcpSet surveyed = survey_targets(truth, spec.survey, spec.seed);
  write_gcp_csv(dir / "gcps.csv", surveyed);
  const auto obs = observe_targets(r.plan, truth, ground, spec.effects.distortion, spec.marking_sigma_px, spec.seed, eo.rolling_shutter_px);
  r.observations = obs.size();
  write_odm_gcp_list(dir / "gcp_list.txt", surveyed, GcpRole::Control, obs, in.frame);
  write_odm_gcp_list(dir / "checkpoints.txt", surveyed, GcpRole::Check, obs, in.frame);
  json summary = {{"schema", "pitlab.flight"}, {"schema_version", 1},
                  {"pitlab_version", std::string(kVersion) + " (" + kGitRevision + ")"}, {"povray", povray_version()},
                  {"flight", spec.name}, {"seed", spec.seed}, {"images", r.plan.shots.size()},
                  {"rendered", r.render.rendered}, {"from_cache", r.render.cached}, {"render_s", r.render.seconds},
                  {"target_observations", obs.size()}, {"config", yaml_to_json(spec.yaml)}};
  write_text_atomically(dir / "flight.json", summary.dump(1) + "\n");
  for (const char* f : {"images.csv", "gcps.csv", "gcp_list.txt", "checkpoints.txt", "truth/poses.json", "truth/targets.csv", "flight.json"})
    r.files.push_back(dir / f);
  return r;
}

}  // namespace pitlab::sim
