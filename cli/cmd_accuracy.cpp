// pitlab accuracy --gcps TRUTH.csv --model ESTIMATE.csv: accuracy statistics of estimated point
// coordinates against surveyed ones (validation/accuracy.hpp), control and check points apart.
// The two files may be in different frames (ENU, ECEF, WGS84, UTM): errors are taken in a local
// ENU frame at the first surveyed point.
#include <fmt/format.h>
#include <memory>

#include "command.hpp"
#include "pitlab/core/error.hpp"
#include "pitlab/core/frame.hpp"
#include "pitlab/core/gcp_io.hpp"
#include "pitlab/validation/accuracy.hpp"

namespace pitlab::cli {
namespace {

void print_report(const char* title, const validation::AccuracyReport& r) {
  fmt::print("{} ({} points)\n", title, r.n);
  fmt::print("  axis   mean (m)    sd (m)  RMSE (m)   bias t   p(bias)  p(normal)\n");
  const char* names[] = {"x", "y", "z"};
  const validation::AxisStats* axes[] = {&r.x, &r.y, &r.z};
  for (int a = 0; a < 3; ++a)
    fmt::print("  {:4} {:+9.4f} {:9.4f} {:9.4f} {:+8.2f} {:9.3f} {:10.3f}\n", names[a], axes[a]->mean, axes[a]->sd, axes[a]->rmse,
               axes[a]->bias_t, axes[a]->bias_p, axes[a]->normal_p);
  fmt::print("  RMSE_H {:.4f} m, RMSE_3D {:.4f} m; NSSDA 95 %: horizontal {:.4f} m{}, vertical {:.4f} m\n", r.rmse_h, r.rmse_3d,
             r.nssda_h95, r.nssda_h_circular ? "" : " (RMSE_x and RMSE_y differ: 2.4477 formula)", r.nssda_v95);
  if (r.rmse_h_per_gsd) fmt::print("  RMSE_H = {:.2f} GSD, RMSE_V = {:.2f} GSD\n", *r.rmse_h_per_gsd, *r.rmse_v_per_gsd);
}

}  // namespace

Runner add_accuracy(CLI::App& app) {
  auto* sub = app.add_subcommand("accuracy", "accuracy of estimated point coordinates against surveyed ones");
  auto truth = std::make_shared<std::string>(), model = std::make_shared<std::string>();
  auto o = std::make_shared<validation::AccuracyOptions>();
  auto gsd = std::make_shared<double>(0.0);
  sub->add_option("--gcps", *truth, "surveyed points (GCP CSV with roles)")->required();
  sub->add_option("--model", *model, "estimated coordinates of the same ids (GCP CSV, same frame)")->required();
  sub->add_option("--survey-h-m", o->survey_rmse_h_m, "RMSE_H of the check-point survey (included as ASPRS Ed. 2 requires)");
  sub->add_option("--survey-v-m", o->survey_rmse_v_m, "RMSE_V of the check-point survey");
  sub->add_option("--gsd-m", *gsd, "ground sample distance, to state the accuracy in GSD")->check(CLI::PositiveNumber);
  return [=]() {
    const GcpSet t = read_gcp_csv(*truth), m = read_gcp_csv(*model);
    if (t.frame.is_named() != m.frame.is_named())
      throw InputError({t.frame.is_named() ? *model : *truth},
                       "no frame stated (add a '# frame: ...' line) while the other file has one: mixed frames cannot be compared");
    // Errors are measured in metres along east, north and up: both sets go into a local ENU frame
    // at the first surveyed point (through GeographicLib), whatever frames they come in.
    Frame enu = t.frame;
    if (t.frame.is_georeferenced() && !t.points.empty()) {
      const FrameConverter to_geo(t.frame, Frame::wgs84());
      const Eigen::Vector3d g = to_geo(t.points.front().position);
      enu = Frame::enu({g.y(), g.x(), g.z()});
    }
    const FrameConverter t_enu(t.frame, enu), m_enu(m.frame, enu);
    validation::AccuracyOptions opts = *o;
    if (*gsd > 0) opts.gsd_m = *gsd;
    for (const GcpRole role : {GcpRole::Control, GcpRole::Check}) {
      std::vector<Eigen::Vector3d> errors;
      for (const Gcp* g : t.with_role(role)) {
        const Gcp* e = m.find(g->id);
        if (!e) throw InputError({*model}, fmt::format("no estimate for {} point {}", to_string(role), g->id));
        errors.push_back(t.frame.is_georeferenced() ? Eigen::Vector3d(m_enu(e->position) - t_enu(g->position))
                                                    : Eigen::Vector3d(e->position - g->position));
      }
      if (errors.empty()) continue;
      const auto r = validation::accuracy_of(errors, opts);
      print_report(role == GcpRole::Control ? "control points (fit residuals, not an accuracy)" : "check points", r);
      if (role == GcpRole::Check) fmt::print("  {}\n", r.asprs_statement);
    }
    return 0;
  };
}

}  // namespace pitlab::cli
