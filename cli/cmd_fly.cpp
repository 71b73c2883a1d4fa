// pitlab fly SCENE.yaml FLIGHT.yaml -o DIR [--plan-only]: builds the scene's truth, plans the
// flight, renders the images with POV-Ray and writes the dataset (sim/survey.hpp).
#include <fmt/format.h>
#include <memory>

#include "command.hpp"
#include "pitlab/core/error.hpp"
#include "pitlab/scenes/scene.hpp"
#include "pitlab/scenes/sun.hpp"
#include "pitlab/sim/survey.hpp"

namespace pitlab::cli {

Runner add_fly(CLI::App& app) {
  auto* sub = app.add_subcommand("fly", "simulate a survey flight over a scene: plan, render, export the dataset");
  auto scene = std::make_shared<std::string>(), flight = std::make_shared<std::string>(), out = std::make_shared<std::string>();
  auto plan_only = std::make_shared<bool>(false), raycast = std::make_shared<bool>(false);
  auto epoch = std::make_shared<std::string>();
  sub->add_option("SCENE", *scene, "scene YAML, e.g. scenes/pool.yaml")->required();
  sub->add_option("FLIGHT", *flight, "flight YAML, e.g. flights/pool_rtk.yaml")->required();
  sub->add_option("-o,--output", *out, "output directory")->required();
  sub->add_flag("--plan-only", *plan_only, "plan only: image count, GSD, coverage, estimated render time");
  sub->add_flag("--raycast", *raycast, "no rendering: a point cloud ray-cast from the plan with the error model (raycast.ply)")
      ->excludes(sub->get_option("--plan-only"));
  sub->add_option("--epoch", *epoch, "fly over this later epoch of the scene (its name in the scene YAML) instead of the first");
  auto render_cache = std::make_shared<std::string>();
  sub->add_option("--render-cache", *render_cache, "content-hashed render cache to use (default DIR/cache/render); flights may share one");
  return [=]() {
    const sim::FlightSpec spec = sim::load_flight(*flight);  // flight errors before the scene's work
    const scenes::BuiltScene s = scenes::build_scene(scenes::load_scene(*scene));
    const std::filesystem::path dir(*out);
    const scenes::SceneFiles files = scenes::write_scene(s, dir / "scene");
    sim::SurveyInputs in{s.frame, &s.ground.mesh, s.targets, s.extent.outer, s.mask.outer, files.pov_include, s.spec.targets.size_m};
    in.time_varying = !s.spec.movers.empty();
    // Sun motion (scenes/sun.hpp): the scene's sun moved as the real one moves since the start.
    const Geodetic anchor = s.frame.anchor();
    const scenes::Sun scene_sun = s.spec.sun;
    in.sun_at = [anchor, scene_sun](const std::string& start_utc, double t_s) {
      return scenes::moved_sun_direction(scene_sun.azimuth_deg, scene_sun.elevation_deg, scenes::parse_utc(start_utc), t_s, anchor.lat_deg,
                                         anchor.lon_deg);
    };
    if (!epoch->empty()) {
      std::string known;
      for (std::size_t e = 1; e < s.epochs.size(); ++e) {
        known += (known.empty() ? "" : ", ") + s.epochs[e].name;
        if (s.epochs[e].name == *epoch) in.ground = &s.epochs[e].ground.mesh, in.pov_include = dir / "scene" / "epochs" / *epoch / "scene.inc";
      }
      if (in.ground == &s.ground.mesh)
        throw Error(fmt::format("fly: --epoch: scene {} has no later epoch '{}' (epochs: {})", s.spec.name, *epoch, known.empty() ? "none" : known));
    }
    const sim::FlightMode mode = *plan_only ? sim::FlightMode::PlanOnly : *raycast ? sim::FlightMode::Raycast : sim::FlightMode::Render;
    const sim::FlightResult r = sim::run_flight(in, spec, dir, mode, *render_cache);
    const sim::FlightPlan& p = r.plan;
    fmt::print("flight:  {} over {} ({}), {} x {} px {}\n", spec.name, s.spec.name, s.spec.kind, p.camera.width_px,
               p.camera.height_px, p.sensor.model);
    if (spec.plan.video.enabled) {
      fmt::print("video:   {} frames at {} fps over {:.1f} m in {:.1f} s, {:.2f} m apart; mean range {:.1f} m, {:.2f} cm/px\n",
                 p.shots.size(), spec.plan.video.fps, p.length_m, p.duration_s, p.trigger_distance_m, p.video_range_m,
                 100 * p.rendered_gsd_m);
    } else {
      fmt::print("plan:    {} images on {} lines, {:.1f} m spacing, {:.2f} m between exposures, {:.0f} % / {:.0f} % overlap\n",
                 p.shots.size(), p.lines, p.line_spacing_m, p.trigger_distance_m, 100 * p.forward_overlap, 100 * p.side_overlap);
      fmt::print("gsd:     {:.2f} cm/px at full resolution, {:.2f} cm/px as rendered; {:.0f} m flown in {:.0f} s\n",
                 100 * p.gsd_m, 100 * p.rendered_gsd_m, p.length_m, p.duration_s);
    }
    fmt::print("cover:   {:.1f} % of the area in >= 2 images, {:.1f} % in >= 3\n", 100 * r.coverage.at_least_2,
               100 * r.coverage.at_least_3);
    if (*plan_only) {
      fmt::print("render:  about {:.0f} s estimated\nwrote:   {}\n", r.estimated_render_s, (dir / "plan.json").string());
      return 0;
    }
    if (*raycast) {
      fmt::print("cloud:   {} points ray-cast (error model of sim/raycast.hpp)\nwrote:   {}\n", r.raycast_points,
                 (dir / "raycast.ply").string());
      return 0;
    }
    fmt::print("render:  {} rendered, {} from cache in {:.1f} s; {} target observations\n", r.render.rendered, r.render.cached,
               r.render.seconds, r.observations);
    fmt::print("wrote:   {}\n", (dir / "images").string());
    for (const auto& f : r.files) fmt::print("         {}\n", f.string());
    return 0;
  };
}

}  // namespace pitlab::cli
