// pitlab convert IN OUT: point clouds between formats (PLY binary/ASCII, CSV, XYZ) and frames.
#include <spdlog/spdlog.h>

#include <memory>
#include <optional>
#include <stdexcept>

#include "command.hpp"
#include "pitlab/core/cloud_io.hpp"
#include "pitlab/core/error.hpp"

namespace pitlab::cli {
namespace {

struct ConvertArgs {
  std::string in, out, from, to;
  bool ascii = false, as_float = false, drop_invalid = false;
};

}  // namespace

// Rotates normals into the target frame by differencing along each normal (exact for the rigid
// ENU <-> ECEF case, first order for map projections); drops them for WGS84 degrees.
void convert_cloud(PointCloud& c, const Frame& to, const std::string& source) {
  const FrameConverter conv(c.frame, to);
  if (conv.is_identity()) return;
  if (c.has_normals() && to.is_geographic()) {
    spdlog::warn("normals dropped: they have no meaning in longitude/latitude degrees");
    c.normals.clear();
  }
  for (std::size_t i = 0; i < c.size(); ++i) {
    const Eigen::Vector3d p = c.positions[i];
    try {
      c.positions[i] = conv(p);
      if (c.has_normals()) {
        constexpr double kStep_m = 1.0;
        const Eigen::Vector3d q = conv(p + kStep_m * c.normals[i].cast<double>());
        c.normals[i] = (q - c.positions[i]).normalized().cast<float>();
      }
    } catch (const Error& e) {
      throw InputError({source, 0, 0, fmt::format("point {}", i + 1)},
                       fmt::format("cannot be converted to {}: {}", to.to_string(), e.what()));
    }
  }
  c.frame = to;
}


Runner add_convert(CLI::App& app) {
  auto* sub = app.add_subcommand("convert", "convert a point cloud between formats (.ply .las .csv .xyz) and frames");
  auto a = std::make_shared<ConvertArgs>();
  sub->add_option("IN", a->in, "input cloud")->required();
  sub->add_option("OUT", a->out, "output cloud; the format follows the extension")->required();
  sub->add_option("--from", a->from, "frame of IN when the file names none");
  sub->add_option("--to", a->to, "output frame: ENU(lat,lon,h), ECEF, WGS84, UTM<zone><N|S> or EPSG:<code>");
  sub->add_flag("--ascii", a->ascii, "write ASCII PLY instead of binary little-endian");
  sub->add_flag("--float", a->as_float, "write PLY positions as float32 (default float64)");
  sub->add_flag("--drop-invalid", a->drop_invalid, "drop points with NaN/infinite coordinates instead of failing");
  return [a]() {
    // Validate every option before reading any data.
    CloudReadOptions ro;
    ro.drop_invalid = a->drop_invalid;
    if (!a->from.empty()) ro.default_frame = frame_option(a->from, "--from");
    const std::optional<Frame> to = a->to.empty() ? std::nullopt : std::optional(frame_option(a->to, "--to"));
    cloud_format_of(a->out);
    PointCloud c = read_cloud(a->in, ro);
    const Frame from = c.frame;
    if (to) convert_cloud(c, *to, a->in);
    // A datum change through PROJ is only as good as the operation it found: say which.
    for (const Frame* f : {&from, static_cast<const Frame*>(&c.frame)})
      if (f->kind() == FrameKind::Epsg && !f->epsg_operation().empty())
        spdlog::info("{} ({}) to WGS84 through PROJ: {}", f->to_string(), f->epsg_name(), f->epsg_operation());
    write_cloud(a->out, c, {a->ascii, a->as_float});
    spdlog::info("wrote {} points in frame {} to {}", c.size(), c.frame.to_string(), a->out);
    return 0;
  };
}

}  // namespace pitlab::cli
