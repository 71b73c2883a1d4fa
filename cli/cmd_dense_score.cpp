// pitlab dense-score CLOUD --mesh MESH --truth-poses POSES --model RECON_DIR --area POLY --gsd-m G:
// a dense cloud (pitlab's, or another tool's in the same frame) scored against a scene's true
// surface as the multi-view stereo benchmarks do (validation/dense_score.hpp), after the
// similarity of the model's camera centres onto the true ones; the table a study's report.json
// carries as dense.score, for one cloud.
#include <fmt/format.h>

#include <cmath>
#include <memory>

#include "command.hpp"
#include "pitlab/core/atomic_file.hpp"
#include "pitlab/core/cloud_io.hpp"
#include "pitlab/core/mesh.hpp"
#include "pitlab/core/polygon_io.hpp"
#include "pitlab/core/ray_caster.hpp"
#include "pitlab/validation/poses.hpp"
#include "study.hpp"

namespace pitlab::cli {
namespace fs = std::filesystem;
using json = nlohmann::json;

Runner add_dense_score(CLI::App& app) {
  auto* sub = app.add_subcommand("dense-score", "accuracy, completeness and F-score of a dense cloud against a scene's true surface (ETH3D's scores)");
  struct Args {
    std::string cloud, mesh, poses, model, area, out;
    double gsd_m = 0.0;
  };
  auto a = std::make_shared<Args>();
  sub->add_option("CLOUD", a->cloud, "dense cloud (PLY, CSV, XYZ) in the model's frame")->required()->check(CLI::ExistingFile);
  sub->add_option("--mesh", a->mesh, "the true surface: a scene's mesh.ply (or an epoch's)")->required()->check(CLI::ExistingFile);
  sub->add_option("--truth-poses", a->poses, "the flight's truth/poses.json")->required()->check(CLI::ExistingFile);
  sub->add_option("--model", a->model, "the cloud's model folder (reconstruction.json and colmap/, e.g. georef/model)")->required()->check(CLI::ExistingDirectory);
  sub->add_option("--area", a->area, "polygon (GeoJSON/CSV): only points and true surface inside it, e.g. scene/extent.geojson")->required()->check(CLI::ExistingFile);
  sub->add_option("--gsd-m", a->gsd_m, "ground sample distance (m): tau = 0.5, 1, 2 and 5 GSD")->required()->check(CLI::PositiveNumber);
  sub->add_option("-o,--output", a->out, "write the scores as JSON (report.json's dense.score)");
  return [a]() {
    const fs::path model(a->model);
    const validation::PoseAccuracy pa = validation::pose_accuracy(validation::read_poses(model / "reconstruction.json"), validation::read_poses(a->poses),
                                                                  validation::PoseAlignment::Similarity);
    const FramedMesh mesh = read_mesh_ply(a->mesh);
    const RayCaster caster(mesh.mesh);
    const Polygon area = read_polygon(a->area);
    const PointCloud cloud = read_cloud(a->cloud);
    std::vector<Eigen::Vector3d> inside;
    for (const auto& p : cloud.positions)
      if (area.contains(p.head<2>())) inside.push_back(p);
    const json s = study::dense_score_json(inside, pa.truth_from_estimate, mesh.mesh, caster, model / "colmap", a->poses, area, a->gsd_m);
    if (s.is_null()) throw InputError({(model / "colmap").string()}, "the model has no camera");
    fmt::print("points:  {} inside the area; {} true-surface samples seen by >= 2 cameras ({} unseen), {:.2f} m apart\n", s["points"].get<std::size_t>(),
               s["samples"].get<std::size_t>(), s["samples_unseen"].get<std::size_t>(), s["sample_spacing_m"].get<double>());
    auto line = [](const std::string& name, const json& j) {
      std::string t = fmt::format("  {:22}", name);
      for (std::size_t k = 0; k < j["f_score"].size(); ++k) {
        auto v = [&](const char* key) { return j[key][k].is_number() ? fmt::format("{:.3f}", j[key][k].get<double>()) : std::string("  -  "); };
        t += fmt::format("  {} {} {}", v("f_score"), v("accuracy"), v("completeness"));
      }
      fmt::print("{}\n", t);
    };
    std::string head = fmt::format("  {:22}", "F / accuracy / completeness at tau =");
    for (const auto& t : s["tau_gsd"]) head += fmt::format("  {:^17}", fmt::format("{} GSD", t.get<double>()));
    fmt::print("{}\n", head);
    line("all", s);
    for (const auto& [k, c] : s["classes"].items()) line(fmt::format("{} ({})", k, c["samples"].get<std::size_t>()), c);
    if (!a->out.empty()) write_text_atomically(a->out, s.dump(1) + "\n");
    return 0;
  };
}

}  // namespace pitlab::cli
