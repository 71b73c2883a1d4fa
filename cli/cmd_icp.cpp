// pitlab icp REF MOV -o DIR: rigid ICP of a moving cloud onto a reference (estimators/icp.hpp).
// Writes DIR/icp.json (transform, statistics, covariance, residual histogram, iteration log),
// DIR/icp_log.csv, DIR/residuals.csv and, when it converged, DIR/aligned.ply: the whole moving
// cloud transformed. A run that did not converge writes icp.json (with the reason) and exits 1.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <filesystem>
#include <memory>

#include "command.hpp"
#include "pitlab/core/atomic_file.hpp"
#include "pitlab/core/cloud_io.hpp"
#include "pitlab/core/error.hpp"
#include "pitlab/core/polygon_io.hpp"
#include "pitlab/core/raster_io.hpp"
#include "pitlab/estimators/icp.hpp"
#include "pitlab/estimators/records.hpp"

namespace pitlab::cli {
namespace {

namespace fs = std::filesystem;

struct IcpArgs {
  std::string ref, mov, out, frame, metric = "point-to-plane", stable_area;
  std::vector<double> max_distance;
  bool scale = false;
  estimators::IcpOptions o;
};

}  // namespace

Runner add_icp(CLI::App& app) {
  auto* sub = app.add_subcommand("icp", "rigid ICP of a moving cloud onto a reference (trimmed; changed areas rejected)");
  auto a = std::make_shared<IcpArgs>();
  sub->add_option("REF", a->ref, "reference cloud (.ply .las .csv .xyz)")->required();
  sub->add_option("MOV", a->mov, "moving cloud, in the same frame")->required();
  sub->add_option("-o,--out", a->out, "output directory")->required();
  sub->add_option("--frame", a->frame, "frame of clouds whose files name none");
  sub->add_option("--metric", a->metric, "point-to-plane or point-to-point")->check(CLI::IsMember({"point-to-plane", "point-to-point"}));
  sub->add_option("--overlap", a->o.overlap, "fraction of pairs kept (0 = estimated by trimmed ICP, 1 = untrimmed)")
      ->check(CLI::Range(0.0, 1.0));
  sub->add_option("--min-overlap", a->o.min_overlap, "lowest overlap estimated and accepted")->check(CLI::Range(0.01, 1.0));
  sub->add_option("--max-distance", a->max_distance, "maximum correspondence distance per stage, metres, decreasing (e.g. 5,1,0.2)")
      ->delimiter(',');
  sub->add_option("--max-iterations", a->o.max_iterations, "over all stages")->check(CLI::PositiveNumber);
  sub->add_flag("--no-gross-phase", [a](std::int64_t) { a->o.gross_phase = false; },
                "no gross phase (untrimmed pairs within a shrinking cap) before trimming");
  sub->add_option("--anderson", a->o.anderson_memory, "Anderson acceleration over the last N steps (0: plain ICP)")->check(CLI::Range(0, 20));
  sub->add_option("--sample-fraction", a->o.sample_fraction, "moving points used for the estimate (seed 000: 0.01)")
      ->check(CLI::Range(1e-6, 1.0));
  sub->add_option("--min-sample", a->o.min_sample, "at least this many moving points (or all)");
  sub->add_option("--max-sample", a->o.max_sample, "at most this many moving points");
  sub->add_option("--coarse-sample", a->o.coarse_sample, "points of the coarse phase (0 = none)");
  sub->add_option("--reference-ratio", a->o.reference_ratio, "reference sample size / moving sample size")->check(CLI::Range(1.0, 1000.0));
  sub->add_option("--normal-neighbours", a->o.normal_neighbours, "neighbours of the reference normals' PCA")->check(CLI::Range(3, 256));
  sub->add_option("--voxel", a->o.voxel_m, "voxel subsample of this size (m) instead of random")->check(CLI::NonNegativeNumber);
  sub->add_option("--stable-area", a->stable_area, "the unchanged area, a polygon (GeoJSON or CSV) or a GeoTIFF whose cells > 0 are stable: only moving points there are used");
  sub->add_flag("--scale", a->scale, "estimate a scale too (off: epochs of one survey)");
  sub->add_flag("!--independent-sigmas", a->o.correlated_covariance,
                "sigmas of independent residuals only (default: allow for the residuals' spatial correlation, measured by their variogram)");
  sub->add_option("--correlation-ranges", a->o.correlation_ranges, "spherical ranges fitted to the residuals' variogram")->check(CLI::Range(1, 2));
  sub->add_option("--seed", a->o.seed, "subsampling seed");
  return [a]() {
    CloudReadOptions ro;
    if (!a->frame.empty()) ro.default_frame = frame_option(a->frame, "--frame");
    estimators::IcpOptions o = a->o;
    o.metric = a->metric == "point-to-point" ? estimators::IcpMetric::PointToPoint : estimators::IcpMetric::PointToPlane;
    o.max_distance_m = a->max_distance;
    o.estimate_scale = a->scale;
    if (const std::string p = o.problem(); !p.empty()) throw Error("icp: " + p);
    const PointCloud ref = read_cloud(a->ref, ro);
    PointCloud mov = read_cloud(a->mov, ro);
    if (!a->stable_area.empty()) {
      if (is_geotiff_path(a->stable_area)) {
        o.stable_mask = read_geotiff(a->stable_area);
        if (!(o.stable_mask->frame == ref.frame)) throw InputError({a->stable_area}, "--stable-area: the raster's frame is not the clouds'");
      } else {
        o.stable_area = read_polygon(a->stable_area, ref.frame);
      }
    }
    const estimators::IcpResult r = estimators::icp(ref, mov, o);

    const fs::path out = a->out;
    fs::create_directories(out);
    write_text_atomically(out / "icp.json", estimators::icp_record(r, o, ref.frame).dump(1) + "\n");
    std::string log = "iteration,stage,max_distance_m,points,pairs,inliers,overlap,rmse_m,step_translation_m,step_rotation_deg,accelerated\n";
    for (const auto& it : r.log)
      log += fmt::format("{},{},{},{},{},{},{:.6f},{:.6f},{:.3e},{:.3e},{}\n", it.iteration, it.stage, it.max_distance_m, it.points, it.pairs, it.inliers,
                         it.overlap, it.rmse_m, it.step_translation_m, it.step_rotation_deg, it.accelerated ? 1 : 0);
    write_text_atomically(out / "icp_log.csv", log);
    std::string hist = "lower_m,upper_m,count\n";
    for (std::size_t i = 0; i < r.residuals.counts.size(); ++i)
      hist += fmt::format("{:.6f},{:.6f},{}\n", r.residuals.lower + i * r.residuals.bin_width,
                          r.residuals.lower + (i + 1) * r.residuals.bin_width, r.residuals.counts[i]);
    write_text_atomically(out / "residuals.csv", hist);
    if (!r.converged) throw Error(fmt::format("icp: {} (see {})", r.status, (out / "icp.json").string()));

    estimators::transform_cloud(r.ref_from_mov, mov);
    write_cloud(out / "aligned.ply", mov);
    const estimators::RigidParameters p = estimators::rigid_parameters(r.ref_from_mov);
    fmt::print("icp: {} after {} iterations ({}, {} of {} moving points{})\n", r.status, r.iterations, to_string(o.metric), r.moving_sample,
               mov.size(), r.stable_points < mov.size() ? fmt::format(", {} on the stable ground", r.stable_points) : std::string());
    fmt::print("  rotation    omega {:+.5f}  phi {:+.5f}  kappa {:+.5f} deg   (sigma {:.5f} {:.5f} {:.5f})\n", p.rotation_deg.x(),
               p.rotation_deg.y(), p.rotation_deg.z(), r.sigma_rotation_deg.x(), r.sigma_rotation_deg.y(), r.sigma_rotation_deg.z());
    fmt::print("  translation {:+.4f} {:+.4f} {:+.4f} m   (sigma {:.4f} {:.4f} {:.4f} m at the inliers' centre)\n", p.translation_m.x(),
               p.translation_m.y(), p.translation_m.z(), r.sigma_translation_m.x(), r.sigma_translation_m.y(), r.sigma_translation_m.z());
    fmt::print("  inlier rmse {:.4f} m, inliers {:.1f} %, overlap {:.1f} %\n", r.inlier_rmse_m, 100 * r.inlier_fraction, 100 * r.overlap);
    fmt::print("  sigmas: {} (independent residuals alone: t_z {:.5f} m)\n", r.correlation.note, r.sigma_translation_independent_m.z());
    fmt::print("wrote {}\n", (out / "aligned.ply").string());
    return 0;
  };
}

}  // namespace pitlab::cli
