// pitlab filter CLOUD -o OUT [--clip POLYGON] [--keep COND...] [--sor-k K --sor-sigma N | --no-sor]:
// a point cloud cleaned for gridding (estimators/filter.hpp): clipped to an area, thresholded on
// its own fields, then statistical outliers removed. Writes OUT (PLY/CSV by extension) and prints what it removed.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <memory>
#include <numeric>

#include "command.hpp"
#include "pitlab/core/cloud_io.hpp"
#include "pitlab/core/error.hpp"
#include "pitlab/core/polygon_io.hpp"
#include "pitlab/estimators/filter.hpp"

namespace pitlab::cli {

Runner add_filter(CLI::App& app) {
  auto* sub = app.add_subcommand("filter", "clean a point cloud for gridding: clip to an area, remove statistical outliers");
  struct Args {
    std::string cloud, out, clip, frame;
    std::vector<std::string> keep;
    estimators::OutlierOptions sor;
    bool no_sor = false;
  };
  auto a = std::make_shared<Args>();
  sub->add_option("CLOUD", a->cloud, "point cloud (.ply .las .csv .xyz)")->required();
  sub->add_option("-o,--out", a->out, "output cloud (.ply or .csv)")->required();
  sub->add_option("--clip", a->clip, "keep the points inside this polygon (GeoJSON or CSV, the cloud's frame)");
  sub->add_option("--keep", a->keep,
                  "keep the points satisfying FIELD OP NUMBER (repeatable; a field of the cloud, x, y, z, or nx, ny, nz of its normals; OP < <= > >= == !=), "
                  "e.g. 'track_length>=3' 'reprojection_error_px<2' 'z>-50'")
      ->allow_extra_args(false);
  sub->add_option("--sor-k", a->sor.neighbours, "statistical outlier filter: neighbours per point")->check(CLI::PositiveNumber);
  sub->add_option("--sor-sigma", a->sor.n_sigma, "statistical outlier filter: threshold in standard deviations")->check(CLI::PositiveNumber);
  sub->add_flag("--no-sor", a->no_sor, "no statistical outlier filter");
  sub->add_option("--frame", a->frame, "frame of a cloud whose file names none");
  return [a]() {
    CloudReadOptions ro;
    if (!a->frame.empty()) ro.default_frame = frame_option(a->frame, "--frame");
    PointCloud cloud = read_cloud(a->cloud, ro);
    const std::size_t n0 = cloud.size();
    if (!a->clip.empty()) {
      const Polygon area = read_polygon(a->clip, cloud.frame);
      std::vector<std::size_t> kept;
      try {
        kept = estimators::inside(cloud, area);
      } catch (const InputError& e) {
        throw InputError({a->clip}, e.message());
      }
      cloud = cloud.select(kept);
      fmt::print("clip:    {} of {} points inside {}\n", cloud.size(), n0, a->clip);
    }
    if (!a->keep.empty()) {
      std::vector<estimators::FieldCondition> conditions;
      for (const std::string& k : a->keep) {
        try {
          conditions.push_back(estimators::parse_field_condition(k));
        } catch (const InputError& e) {
          throw Error("--keep: " + e.message());
        }
      }
      std::vector<std::size_t> kept;
      try {
        kept = estimators::satisfying(cloud, conditions);
      } catch (const InputError& e) {
        throw InputError({a->cloud}, e.message());
      }
      const std::size_t before = cloud.size();
      cloud = cloud.select(kept);
      fmt::print("keep:    {} of {} points satisfy {}\n", cloud.size(), before, fmt::join(a->keep, " and "));
    }
    if (!a->no_sor) {
      const auto r = estimators::statistical_outliers(cloud, a->sor);
      fmt::print("sor:     {} outliers removed (mean distance to {} neighbours {:.4f} m, sd {:.4f} m, threshold {:.4f} m)\n", r.removed,
                 a->sor.neighbours, r.mean_m, r.sd_m, r.threshold_m);
      cloud = cloud.select(r.kept);
    }
    if (cloud.size() == 0) throw Error(fmt::format("filter: no point of {} is left", a->cloud));
    write_cloud(a->out, cloud);
    fmt::print("wrote {} ({} of {} points)\n", a->out, cloud.size(), n0);
    return 0;
  };
}

}  // namespace pitlab::cli
