// pitlab orient CLOUD --radius R -o OUT.ply: local plane fits (estimators/planes.hpp) with dip, dip
// direction and strike per point, seed 003's colouring (hue = strike, saturation = dip), and the
// joint sets found among the planar fits. Writes OUT (PLY or CSV) and the joint sets as OUT.json.
#include <fmt/format.h>

#include <filesystem>
#include <memory>

#include "command.hpp"
#include "pitlab/core/atomic_file.hpp"
#include "pitlab/core/cloud_io.hpp"
#include "pitlab/core/config.hpp"
#include "pitlab/core/error.hpp"
#include "pitlab/core/version.hpp"
#include "pitlab/estimators/m3c2.hpp"
#include "pitlab/estimators/planes.hpp"

namespace pitlab::cli {

Runner add_orient(CLI::App& app) {
  auto* sub = app.add_subcommand("orient", "plane fits, dip / dip direction per point and joint sets of a point cloud (rock faces)");
  struct Args {
    std::string cloud, out, frame;
    double spacing_m = 0.0, min_planarity = 0.85;
    estimators::PlaneFitOptions fit;
    estimators::JointSetOptions sets;
  };
  auto a = std::make_shared<Args>();
  sub->add_option("CLOUD", a->cloud, "point cloud (.ply .las .csv .xyz)")->required();
  sub->add_option("-o,--out", a->out, "output cloud of fit centres (.ply or .csv); the joint sets go beside it as .json")->required();
  sub->add_option("--radius", a->fit.radius_m, "radius of the plane fits, m (seed 003: 0.225 at dense sites, 0.75 at sparse ones)")
      ->required()
      ->check(CLI::PositiveNumber);
  sub->add_option("--min-points", a->fit.min_points, "fewest points for a fit")->check(CLI::Range(3, 1000000));
  sub->add_option("--spacing", a->spacing_m, "fit at one point per cube of this size, m (0: at every point)")->check(CLI::NonNegativeNumber);
  sub->add_option("--min-planarity", a->min_planarity, "fits below this planarity (edges, corners) join no joint set")->check(CLI::Range(0.0, 1.0));
  sub->add_option("--cone", a->sets.cone_deg, "joint-set cone half angle, degrees");
  sub->add_option("--min-fraction", a->sets.min_fraction, "smallest joint set, as a fraction of the planar fits");
  sub->add_option("--max-sets", a->sets.max_sets, "most joint sets");
  sub->add_option("--frame", a->frame, "frame of a cloud whose file names none");
  return [a]() {
    CloudReadOptions ro;
    if (!a->frame.empty()) ro.default_frame = frame_option(a->frame, "--frame");
    if (const std::string p = a->fit.problem(); !p.empty()) throw InputError({}, p);
    if (const std::string p = a->sets.problem(); !p.empty()) throw InputError({}, p);
    const PointCloud cloud = read_cloud(a->cloud, ro);
    const auto centres = a->spacing_m > 0 ? estimators::core_points(cloud, estimators::CoreLayout::Subsample, a->spacing_m)
                                          : estimators::core_points(cloud, estimators::CoreLayout::All);
    const auto fits = estimators::fit_planes(cloud, centres, a->fit);
    std::vector<Eigen::Vector3d> poles;
    std::vector<std::size_t> pole_of;  // fit index per pole
    std::size_t fitted = 0;
    for (std::size_t i = 0; i < fits.size(); ++i) {
      if (!fits[i].ok()) continue;
      ++fitted;
      if (fits[i].planarity >= a->min_planarity) poles.push_back(fits[i].normal), pole_of.push_back(i);
    }
    if (fitted == 0)
      throw InputError({}, fmt::format("orient: no plane could be fitted in {} (fewer than {} points within {} m everywhere): use a larger --radius",
                                       a->cloud, a->fit.min_points, a->fit.radius_m));
    const auto sets = estimators::joint_sets(poles, a->sets);

    PointCloud out;
    out.frame = cloud.frame;
    out.positions = centres;
    out.normals.resize(centres.size());
    out.colors.resize(centres.size());
    const std::vector<std::pair<const char*, ValueType>> names = {
        {"dip_deg", ValueType::Float32},  {"dip_direction_deg", ValueType::Float32}, {"strike_deg", ValueType::Float32},
        {"fit_rms_m", ValueType::Float32}, {"planarity", ValueType::Float32},        {"linearity", ValueType::Float32},
        {"n", ValueType::UInt32},          {"joint_set", ValueType::Int16}};
    for (const auto& [name, type] : names) out.add_field(name, type);
    std::vector<std::vector<double>*> f;
    for (const auto& [name, type] : names) f.push_back(&out.field(name)->values);
    std::vector<int> set_of(fits.size(), -1);
    for (std::size_t k = 0; k < pole_of.size(); ++k) set_of[pole_of[k]] = sets.membership[k];
    for (std::size_t i = 0; i < fits.size(); ++i) {
      const auto& p = fits[i];
      out.normals[i] = p.normal.cast<float>();
      out.colors[i] = estimators::orientation_colour(p.orientation);
      const double v[] = {p.orientation.dip_deg, p.orientation.dip_direction_deg, p.ok() ? p.orientation.strike_deg() : std::nan(""),
                          p.rms_m, p.planarity, p.linearity, static_cast<double>(p.count), static_cast<double>(set_of[i])};
      for (std::size_t k = 0; k < f.size(); ++k) (*f[k])[i] = v[k];
    }

    nlohmann::json j;
    j["schema"] = "pitlab.orient";
    j["schema_version"] = 1;
    j["pitlab_version"] = kVersion;
    j["cloud"] = a->cloud;
    j["frame"] = cloud.frame.to_string();
    j["options"] = {{"radius_m", a->fit.radius_m}, {"min_points", a->fit.min_points}, {"spacing_m", a->spacing_m},
                    {"min_planarity", a->min_planarity}, {"cone_deg", a->sets.cone_deg}, {"min_fraction", a->sets.min_fraction},
                    {"max_sets", a->sets.max_sets}};
    j["fits"] = {{"centres", centres.size()}, {"fitted", fitted}, {"planar", poles.size()}};
    j["joint_sets"] = nlohmann::json::array();
    fmt::print("orient:  {} centres, {} fitted, {} planar (planarity >= {})\n", centres.size(), fitted, poles.size(), a->min_planarity);
    fmt::print("{:>4} {:>8} {:>8} {:>8} {:>7} {:>7} {:>8} {:>8} {:>8}\n", "set", "dipdir", "dip", "strike", "count", "share", "kappa",
               "a95_deg", "rms_deg");
    for (std::size_t s = 0; s < sets.sets.size(); ++s) {
      const auto& e = sets.sets[s];
      j["joint_sets"].push_back({{"dip_direction_deg", e.orientation.dip_direction_deg}, {"dip_deg", e.orientation.dip_deg},
                                 {"strike_deg", e.orientation.strike_deg()}, {"count", e.count}, {"fraction", e.fraction},
                                 {"kappa", e.kappa}, {"alpha95_deg", e.alpha95_deg}, {"rms_angle_deg", e.rms_angle_deg}});
      fmt::print("{:>4} {:>8.1f} {:>8.1f} {:>8.1f} {:>7} {:>6.1f}% {:>8.0f} {:>8.2f} {:>8.2f}\n", s, e.orientation.dip_direction_deg,
                 e.orientation.dip_deg, e.orientation.strike_deg(), e.count, 100 * e.fraction, e.kappa, e.alpha95_deg, e.rms_angle_deg);
    }
    write_cloud(a->out, out);
    const std::filesystem::path summary = std::filesystem::path(a->out).replace_extension(".json");
    write_text_atomically(summary, j.dump(1) + "\n");
    fmt::print("wrote {} and {}\n", a->out, summary.string());
    return 0;
  };
}

}  // namespace pitlab::cli
