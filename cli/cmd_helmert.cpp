// pitlab helmert estimate PAIRS.csv: a 7-, 4- or 3-parameter Helmert transformation from point
// pairs (estimators/helmert.hpp), with parameter sigmas, residuals and optional data snooping.
// PAIRS.csv has a header naming id, src_x, src_y, src_z, dst_x, dst_y, dst_z and optionally
// src_sx, src_sy, src_sz, dst_sx, dst_sy, dst_sz (1-sigma, metres; defaults 0 and 1).
#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <map>
#include <memory>

#include "command.hpp"
#include "pitlab/core/error.hpp"
#include "pitlab/estimators/helmert.hpp"
#include "pitlab/estimators/helmert_io.hpp"

namespace pitlab::cli {

Runner add_helmert(CLI::App& app) {
  auto* sub = app.add_subcommand("helmert", "Helmert (similarity) transformations between point sets");
  sub->require_subcommand(1, 1);
  auto* est = sub->add_subcommand("estimate", "estimate a transformation from point pairs dst = s R src + t");
  auto path = std::make_shared<std::string>();
  auto params = std::make_shared<int>(7);
  auto convention = std::make_shared<std::string>("position-vector");
  auto snoop = std::make_shared<bool>(false);
  est->add_option("PAIRS", *path,
                  "CSV of point pairs: a header naming id, src_x, src_y, src_z, dst_x, dst_y, dst_z and optionally "
                  "src_sx, src_sy, src_sz, dst_sx, dst_sy, dst_sz (1-sigma, metres; defaults 0 and 1); ids unique")
      ->required();
  est->add_option("--parameters", *params, "7 (similarity), 4 (shift + yaw) or 3 (shift)")->check(CLI::IsMember({3, 4, 7}));
  est->add_option("--convention", *convention, "rotation sign convention of the printed angles")
      ->check(CLI::IsMember({"position-vector", "coordinate-frame"}));
  est->add_flag("--snoop", *snoop, "Baarda data snooping: drop pairs with |w| > 3.29 one by one and re-estimate");
  return [=]() {
    estimators::HelmertOptions o;
    o.model = *params == 7 ? estimators::HelmertModel::Similarity7
              : *params == 4 ? estimators::HelmertModel::ShiftYaw4
                             : estimators::HelmertModel::Shift3;
    o.convention = *convention == "position-vector" ? estimators::RotationConvention::PositionVector
                                                    : estimators::RotationConvention::CoordinateFrame;
    const auto pairs = estimators::read_point_pairs(*path);
    estimators::SnoopingResult s;
    try {
      s = *snoop ? estimators::snoop_blunders(pairs, o) : estimators::SnoopingResult{estimators::estimate_helmert(pairs, o), {}, {}};
    } catch (const InputError& e) {
      throw InputError({*path}, e.message());
    }
    const auto& r = s.estimate;
    const auto& p = r.parameters;
    for (const std::string& w : {estimators::helmert_geometry_warning(r), estimators::helmert_model_warning(r)})
      if (!w.empty()) spdlog::warn("{}: {}", *path, w);
    fmt::print("model:      {}-parameter, {} pairs, redundancy {}, {} iterations, condition number {:.3g}\n", *params,
               r.residuals.size(), r.redundancy, r.iterations, r.condition_number);
    fmt::print("convention: {}\n", estimators::to_string(p.convention));
    const char* names[] = {"tx (m)", "ty (m)", "tz (m)", "rx (\")", "ry (\")", "rz (\")", "dS (ppm)"};
    const double values[] = {p.translation_m.x(), p.translation_m.y(), p.translation_m.z(), p.rotation_arcsec.x(),
                             p.rotation_arcsec.y(), p.rotation_arcsec.z(), p.scale_ppm};
    for (int k = 0; k < 7; ++k) fmt::print("  {:9} {:+18.6f} +- {:.6f}\n", names[k], values[k], r.sigmas(k));
    fmt::print("sigma0^2:   {:.4f} (a-posteriori variance factor; 1 when the input sigmas are right)\n", r.sigma0_squared);
    fmt::print("residuals:  id, dx dy dz (m), w_x w_y w_z (Baarda)\n");
    for (const auto& v : r.residuals)
      fmt::print("  {:8} {:+.4f} {:+.4f} {:+.4f}   {:+.2f} {:+.2f} {:+.2f}\n", v.id, v.residual_m.x(), v.residual_m.y(),
                 v.residual_m.z(), v.normalised.x(), v.normalised.y(), v.normalised.z());
    for (std::size_t i = 0; i < s.rejected.size(); ++i) fmt::print("rejected:   {} (|w| = {:.2f})\n", s.rejected[i], s.rejected_w[i]);
    return 0;
  };
}

}  // namespace pitlab::cli
