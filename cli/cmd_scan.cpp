// pitlab scan SCENE.yaml --station E,N,U -o scan.ply: a terrestrial laser scan of a scene's true
// surface from a ground station (sim/raycast.hpp laser_scan), the independent reference of seed 001.
#include <fmt/format.h>
#include <memory>

#include "command.hpp"
#include "pitlab/core/cloud_io.hpp"
#include "pitlab/core/ray_caster.hpp"
#include "pitlab/scenes/scene.hpp"
#include "pitlab/sim/raycast.hpp"

namespace pitlab::cli {

Runner add_scan(CLI::App& app) {
  auto* sub = app.add_subcommand("scan", "simulate a terrestrial laser scan of a scene from a station");
  auto scene = std::make_shared<std::string>(), out = std::make_shared<std::string>();
  auto station = std::make_shared<std::vector<double>>();
  auto o = std::make_shared<sim::ScanOptions>();
  sub->add_option("SCENE", *scene, "scene YAML")->required();
  sub->add_option("-o,--output", *out, "output point cloud (.ply, .las, .csv)")->required();
  sub->add_option("--station", *station, "scanner origin E,N,U in the scene's ENU metres")->required()->expected(3)->delimiter(',');
  sub->add_option("--step-deg", o->step_deg, "angular step (default 0.1)")->check(CLI::PositiveNumber);
  sub->add_option("--elevation-deg", o->elevation_from_deg, "lowest elevation (default -60)");
  sub->add_option("--max-range-m", o->max_range_m, "maximum range (default 1000)")->check(CLI::PositiveNumber);
  sub->add_option("--sigma-range-m", o->sigma_range_m, "range noise, 1 sigma (default 0.015, a Riegl VZ-4000)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--seed", o->seed, "noise seed (default 1)");
  return [=]() {
    const scenes::BuiltScene s = scenes::build_scene(scenes::load_scene(*scene));
    sim::ScanOptions opts = *o;
    opts.station = {(*station)[0], (*station)[1], (*station)[2]};
    const RayCaster ground(s.ground.mesh);
    const PointCloud cloud = sim::laser_scan(ground, opts, s.frame);
    write_cloud(*out, cloud);
    fmt::print("scan:    {} points from ({}, {}, {}) at {} degree steps, range sigma {} m\nwrote:   {}\n", cloud.size(),
               opts.station.x(), opts.station.y(), opts.station.z(), opts.step_deg, opts.sigma_range_m, *out);
    return 0;
  };
}

}  // namespace pitlab::cli
