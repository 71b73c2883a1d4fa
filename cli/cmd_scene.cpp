// pitlab scene build SCENE.yaml -o DIR | pitlab scene info SCENE.yaml
#include <spdlog/spdlog.h>

#include <fmt/format.h>
#include <memory>

#include "command.hpp"
#include "pitlab/scenes/scene.hpp"

namespace pitlab::cli {
namespace {

void print_summary(const scenes::BuiltScene& s) {
  fmt::print("scene:   {} ({}), seed {}\nframe:   {}\n", s.spec.name, s.spec.kind, s.spec.seed, s.frame.to_string());
  fmt::print("extent:  {:.1f} m^2, mesh {} triangles (closed solid)\n", s.extent.area(), s.triangles);
  for (const auto& v : s.volumes)
    if (v.closed_form_m3)
      fmt::print("volume:  {} = {:.6f} m^3 (closed form {:.6f} m^3)\n", v.name, v.mesh_m3, *v.closed_form_m3);
    else
      fmt::print("volume:  {} = {:.6f} m^3 (mesh only: no closed form)\n", v.name, v.mesh_m3);
  fmt::print("targets: {} control, {} check\n", s.targets.with_role(GcpRole::Control).size(),
             s.targets.with_role(GcpRole::Check).size());
  for (std::size_t e = 1; e < s.epochs.size(); ++e) {
    const auto& t = s.epochs[e];
    fmt::print("epoch:   {}: excavated {:.3f} m^3, deposited {:.3f} m^3, net {:+.3f} m^3", t.name, t.excavated_m3,
               t.deposited_m3, t.net_m3);
    for (const auto& ed : t.edits)
      if (ed.type == "landslide")
        fmt::print(", landslide of {:.3f} m^3 moved {:.2f} m", ed.volume_m3, ed.displacement_m.norm());
    fmt::print("\n");
  }
}

}  // namespace

Runner add_scene(CLI::App& app) {
  auto* sub = app.add_subcommand("scene", "build ground-truth scenes and their truth files");
  sub->require_subcommand(1, 1);
  auto path = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto* build = sub->add_subcommand("build", "write mesh.ply, truth.json, dsm.tif, mask.geojson, extent.geojson, targets.csv");
  build->add_option("SCENE", *path, "scene YAML, e.g. scenes/pool.yaml")->required();
  build->add_option("-o,--output", *out, "output directory")->required();
  auto* info = sub->add_subcommand("info", "summarise a scene (volumes, targets) without writing anything");
  info->add_option("SCENE", *path, "scene YAML")->required();
  return [path, out, build]() {
    const scenes::BuiltScene s = scenes::build_scene(scenes::load_scene(*path));
    print_summary(s);
    if (build->parsed()) {
      const auto files = scenes::write_scene(s, *out);
      fmt::print("wrote:   {}\n", files.truth.string());
      for (const auto& p : {files.mesh, files.dsm, files.mask, files.extent, files.targets, files.pov_include, files.pov_preview})
        fmt::print("         {}\n", p.string());
    }
    return 0;
  };
}

}  // namespace pitlab::cli
