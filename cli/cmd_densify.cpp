// pitlab densify RECON_DIR -o DIR [--step 2]: dense matching of a reconstruction's oriented images
// (estimators/dense.hpp). RECON_DIR is the output of pitlab reconstruct or pitlab georef
// (reconstruction.json for the image paths and frame, colmap/ for the poses and sparse points).
// Writes DIR/dense.ply and DIR/dense.json (the pairs and their counts).
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>

#include "command.hpp"
#include "pitlab/core/atomic_file.hpp"
#include "pitlab/core/cloud_io.hpp"
#include "pitlab/core/config.hpp"
#include "pitlab/core/error.hpp"
#include "pitlab/core/median.hpp"
#include "pitlab/core/polygon_io.hpp"
#include "pitlab/core/raster_io.hpp"
#include "pitlab/estimators/dense.hpp"
#include "pitlab/estimators/model_io.hpp"

namespace pitlab::cli {
namespace fs = std::filesystem;
using json = nlohmann::json;

OrientedImages oriented_images(const fs::path& recon) {
  const fs::path rj_path = recon / "reconstruction.json";
  if (!fs::exists(rj_path)) throw InputError({rj_path.string()}, "no reconstruction.json (is this a pitlab reconstruct or georef folder?)");
  const json rj = read_json(rj_path);
  std::map<std::string, fs::path> path_of;
  for (const auto& e : rj.at("images"))
    if (e.contains("name") && e.contains("path")) path_of[e["name"].get<std::string>()] = e["path"].get<std::string>();
  OrientedImages oi;
  const estimators::BundleProblem model = estimators::bundle_problem_of(recon / "colmap", oi.names);
  for (std::size_t i = 0; i < oi.names.size(); ++i) {
    const auto it = path_of.find(oi.names[i]);
    if (it == path_of.end() || it->second.empty())
      throw InputError({rj_path.string()}, fmt::format("image '{}' of the model has no path in reconstruction.json", oi.names[i]));
    oi.images.push_back({it->second, oi.names[i], model.poses[i]});
  }
  oi.camera = model.camera;
  oi.sparse = model.points;
  try {
    oi.frame = Frame::parse(rj.value("frame", ""));
  } catch (const std::exception&) {
    oi.frame = Frame{};  // an arbitrary model frame
  }
  return oi;
}

Runner add_densify(CLI::App& app) {
  auto* sub = app.add_subcommand("densify", "dense matching of a reconstruction's oriented images (semi-global matching of rectified pairs, or multi-view PatchMatch)");
  struct Args {
    std::string recon, out, area;
    double cell_m = 0.0;  // 0: from the point spacing
    estimators::DenseOptions o;
  };
  auto a = std::make_shared<Args>();
  sub->add_option("RECON_DIR", a->recon, "output folder of pitlab reconstruct or pitlab georef (reconstruction.json, colmap/)")->required();
  sub->add_option("-o,--output", a->out, "output directory")->required();
  sub->add_option_function<std::string>(
         "--matcher", [a](const std::string& m) { a->o.matcher = m == "patchmatch" ? estimators::DenseMatcher::PatchMatch : estimators::DenseMatcher::Sgm; },
         "sgm: semi-global matching of rectified pairs; patchmatch: multi-view PatchMatch with slanted planes (default sgm)")
      ->check(CLI::IsMember({"sgm", "patchmatch"}));
  sub->add_option("--cache", a->o.cache_dir, "PatchMatch: keep depth maps here by content hash, to redo only the fusion");
  sub->add_option("--pm-sources", a->o.pm_sources, "PatchMatch: source views per image (1-8)")->check(CLI::Range(1, 8));
  sub->add_option("--pm-iterations", a->o.pm_iterations, "PatchMatch: red-black sweeps (1-20)")->check(CLI::Range(1, 20));
  sub->add_option("--pm-max-cost", a->o.pm_max_cost, "PatchMatch: largest 1 - NCC kept")->check(CLI::Range(0.01, 2.0));
  sub->add_option("--pm-stride", a->o.pm_stride,
                  "PatchMatch: a plane every STRIDE pixels in x and y (1 or 2); points between them (--step 1) on the plane of the pixel above-left")
      ->check(CLI::Range(1, 2));
  sub->add_option("--pm-smoothing", a->o.pm_smoothing_px, "PatchMatch: Gaussian sigma (pixels) applied to the images before matching (0: none)")
      ->check(CLI::Range(0.0, 5.0));
  sub->add_option("--pm-bilateral", a->o.pm_bilateral_sigma,
                  "PatchMatch: weigh the NCC window by grey-level similarity to its centre, Gaussian sigma in grey levels 0-255 (0: plain NCC)")
      ->check(CLI::Range(0.0, 255.0));
  sub->add_option("--step", a->o.step_px, "one point per STEP x STEP reference pixels")->check(CLI::PositiveNumber);
  sub->add_option("--block", a->o.block_size, "SGBM block size (odd)")->check(CLI::PositiveNumber);
  sub->add_flag("--all-points", [a](std::int64_t) { a->o.nearest_only = false; }, "keep every pair's points, not only those of the nearest image");
  sub->add_option("--p1", a->o.p1, "SGM penalty P1 per block pixel")->check(CLI::PositiveNumber);
  sub->add_option("--p2", a->o.p2, "SGM penalty P2 per block pixel")->check(CLI::PositiveNumber);
  sub->add_flag("--all-paths", a->o.all_paths, "SGM along 8 paths (slower)");
  sub->add_option("--upsample", a->o.upsample, "match at this multiple of the image resolution (1-4)")->check(CLI::Range(1, 4));
  sub->add_option("--matching-sigma-px", a->o.matching_sigma_px, "matching precision for the sigma_depth_m field")->check(CLI::PositiveNumber);
  sub->add_option("--partners", a->o.partners, "depth maps per image: its best neighbour, then the best in other directions (1-4)")
      ->check(CLI::Range(1, 4));
  sub->add_option("--min-views", a->o.min_consistent_views, "other depth maps that must agree with a point (0: no consistency check)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--consistency-sigmas", a->o.consistency_sigmas, "depth agreement within this many combined depth sigmas")->check(CLI::PositiveNumber);
  sub->add_option("--max-violations", a->o.max_free_space_violations, "drop a point that more views than this saw beyond (-1: no test)");
  sub->add_flag("--no-support-rule", [a](std::int64_t) { a->o.violations_below_support = false; },
                "PatchMatch: drop a point that more than --max-violations views saw beyond, however many agree with it (by default a "
                "point stays while fewer views saw beyond it than agree with it)");
  sub->add_option("--max-normal-angle", a->o.max_normal_angle_deg, "normal agreement within this angle (degrees)")->check(CLI::Range(0.0, 180.0));
  sub->add_option("--area", a->area, "polygon (GeoJSON/CSV) inside which to report holes: cells of --hole-cell with no point (writes holes.tif)")
      ->check(CLI::ExistingFile);
  sub->add_option("--hole-cell", a->cell_m, "cell size of the holes report (m; default 1.2 x the median point spacing, depth / focal x step, to the cm)")
      ->check(CLI::PositiveNumber);
  return [a]() {
    const fs::path recon(a->recon), out(a->out);
    OrientedImages oi = oriented_images(recon);
    std::vector<estimators::DenseImage>& images = oi.images;
    const std::vector<std::string>& names = oi.names;
    const estimators::DenseResult r = estimators::densify(oi.camera, images, oi.sparse, a->o);
    PointCloud cloud = r.cloud;
    cloud.frame = oi.frame;
    fs::create_directories(out);
    write_cloud(out / "dense.ply", cloud);
    json pairs = json::array();
    std::set<int> used;
    for (const auto& p : r.pairs) {
      if (p.neighbour >= 0) used.insert(p.reference);
      pairs.push_back({{"reference", names[static_cast<std::size_t>(p.reference)]},
                       {"neighbour", p.neighbour >= 0 ? json(names[static_cast<std::size_t>(p.neighbour)]) : json(nullptr)},
                       {"base_m", p.base_m}, {"depth_m", p.depth_m}, {"overlap", p.overlap}, {"min_disparity", p.min_disparity},
                       {"disparities", p.disparities}, {"vertical", p.vertical}, {"matched", p.matched}, {"kept", p.kept}});
      if (!p.sources.empty()) {
        json src = json::array();
        for (int k : p.sources) src.push_back(names[static_cast<std::size_t>(k)]);
        pairs.back()["sources"] = src;
      }
    }
    json j{{"schema", "pitlab.dense"}, {"schema_version", 1}, {"frame", cloud.frame.to_string()}, {"points", cloud.size()},
                 {"images", names.size()}, {"images_paired", used.size()}, {"seconds", r.seconds},
                 {"seconds_per_image", r.seconds / static_cast<double>(names.size())},
                 {"points_per_second", r.seconds > 0 ? static_cast<double>(cloud.size()) / r.seconds : 0.0},
                 {"options", {{"matcher", a->o.matcher == estimators::DenseMatcher::PatchMatch ? "patchmatch" : "sgm"}, {"step_px", a->o.step_px}, {"partners", a->o.partners}, {"block_size", a->o.block_size}, {"matching_sigma_px", a->o.matching_sigma_px},
                              {"min_consistent_views", a->o.min_consistent_views}, {"consistency_sigmas", a->o.consistency_sigmas},
                              {"max_normal_angle_deg", a->o.max_normal_angle_deg}}},
                 {"pairs", pairs}};
    if (a->o.matcher == estimators::DenseMatcher::PatchMatch) {
      j["options"]["pm_stride"] = a->o.pm_stride, j["options"]["pm_smoothing_px"] = a->o.pm_smoothing_px;
      j["options"]["pm_bilateral_sigma"] = a->o.pm_bilateral_sigma;
    }
    if (!a->area.empty()) {
      double cell = a->cell_m;
      if (!(cell > 0)) {
        // A cell a little larger than the spacing of the points, so that a cell without one is a
        // hole rather than a gap of the sampling.
        std::vector<double> spacing;
        for (const auto& p : r.pairs)
          if (p.neighbour >= 0 && p.depth_m > 0) spacing.push_back(p.depth_m / oi.camera.fx_px * a->o.step_px);
        if (spacing.empty()) throw Error("densify: no image was paired: no point spacing to size the holes report's cells (give --hole-cell)");
        cell = std::ceil(120.0 * upper_median(spacing)) / 100.0;
      }
      const estimators::Coverage c = estimators::coverage_of(cloud, read_polygon(a->area), cell);
      write_geotiff(out / "holes.tif", c.counts);
      j["coverage"] = {{"area", a->area}, {"cell_m", c.cell_m}, {"cells", c.cells}, {"covered", c.covered}, {"fraction", c.fraction},
                        {"hole_regions", c.hole_regions}, {"largest_hole_m2", c.largest_hole_m2}, {"counts_raster", "holes.tif"}};
      fmt::print("cover:   {:.2f} % of {} cells of {} m inside {}; {} holes, the largest {:.2f} m^2\n", 100.0 * c.fraction, c.cells, c.cell_m,
                 a->area, c.hole_regions, c.largest_hole_m2);
      // One partner per image covers each ground point in few depth maps where the overlap is low
      // for the relief (a dump's plateau nearer the camera): 45 % of seed 001's dump, 91 % with two.
      if (c.fraction < 0.8 && a->o.partners == 1)
        spdlog::warn("densify: under 80 % of the area covered: --partners 2 matches each image with its neighbours on both sides");
    }
    write_text_atomically(out / "dense.json", j.dump(1) + "\n");
    fmt::print("dense:   {} points from {} of {} images in {:.1f} s ({:.2f} s per image)\n", cloud.size(), used.size(), names.size(), r.seconds,
               r.seconds / static_cast<double>(names.size()));
    fmt::print("wrote:   {}\n         {}\n", (out / "dense.ply").string(), (out / "dense.json").string());
    return 0;
  };
}

}  // namespace pitlab::cli
