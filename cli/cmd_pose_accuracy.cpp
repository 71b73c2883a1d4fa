// pitlab pose-accuracy ESTIMATED.json TRUE_POSES.json [--align similarity|none]: camera pose errors
// of a reconstruction against a simulated flight's true poses (validation/poses.hpp).
#include <fmt/format.h>
#include <memory>

#include "command.hpp"
#include "pitlab/validation/poses.hpp"

namespace pitlab::cli {

Runner add_pose_accuracy(CLI::App& app) {
  auto* sub = app.add_subcommand("pose-accuracy", "camera pose errors of a reconstruction against the true poses of a flight");
  struct Args {
    std::string estimated, truth, align = "similarity";
    double gsd_m = 0.0;
    bool per_image = false;
  };
  auto a = std::make_shared<Args>();
  sub->add_option("ESTIMATED", a->estimated, "reconstruction.json (pitlab reconstruct) or a COLMAP text model folder")->required();
  sub->add_option("TRUTH", a->truth, "truth/poses.json (pitlab fly)")->required();
  sub->add_option("--align", a->align, "similarity: shape error after a 7-parameter fit of the centres; none: as georeferenced")
      ->check(CLI::IsMember({"similarity", "none"}));
  sub->add_option("--gsd-m", a->gsd_m, "ground sample distance, to state the errors in GSD")->check(CLI::PositiveNumber);
  sub->add_flag("--per-image", a->per_image, "list every image's error");
  return [a]() {
    const auto r = validation::pose_accuracy(validation::read_poses(a->estimated), validation::read_poses(a->truth),
                                             a->align == "none" ? validation::PoseAlignment::None : validation::PoseAlignment::Similarity);
    fmt::print("compared: {} images ({} of the truth missing), alignment {}\n", r.compared, r.missing.size(), a->align);
    if (a->align == "similarity") fmt::print("scale:    {:.6f} (truth / estimate)\n", r.truth_from_estimate.scale);
    fmt::print("centres:  RMSE {:.4f} m (horizontal {:.4f} m, vertical {:.4f} m)\n", r.centre_rmse_m, r.centre_rmse_h_m, r.centre_rmse_v_m);
    if (a->gsd_m > 0) fmt::print("          = {:.2f} GSD\n", r.centre_rmse_m / a->gsd_m);
    if (r.rotation_determined) fmt::print("rotation: RMSE {:.4f} deg\n", r.rotation_rmse_deg);
    else fmt::print("rotation: not determined (the centres lie on one line: the similarity's roll about it is free)\n");
    if (a->per_image)
      for (const auto& e : r.errors)
        fmt::print("  {:16} {:+8.4f} {:+8.4f} {:+8.4f} m  {:7.4f} deg\n", e.name, e.centre_m.x(), e.centre_m.y(), e.centre_m.z(), e.rotation_deg);
    for (const auto& m : r.missing) fmt::print("missing:  {}\n", m);
    return 0;
  };
}

}  // namespace pitlab::cli
