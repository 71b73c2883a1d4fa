// pitlab ortho RECON_DIR DSM.tif -o ORTHO.tif: an orthomosaic of a georeferenced model's images on
// a DSM's grid (estimators/dense.hpp orthomosaic: the most nadir view per cell, no occlusion
// test), an RGBA GeoTIFF in the DSM's CRS, for checking targets and edges in a GIS.
#include <fmt/format.h>

#include <memory>

#include "command.hpp"
#include "pitlab/core/error.hpp"
#include "pitlab/core/raster_io.hpp"

namespace pitlab::cli {
namespace fs = std::filesystem;

Runner add_ortho(CLI::App& app) {
  auto* sub = app.add_subcommand("ortho", "orthomosaic of a georeferenced model's images on a DSM's grid (RGBA GeoTIFF)");
  struct Args {
    std::string recon, dsm, out;
  };
  auto a = std::make_shared<Args>();
  sub->add_option("RECON_DIR", a->recon, "georeferenced model: output folder of pitlab georef (its model/) or a georeferenced reconstruct")->required();
  sub->add_option("DSM", a->dsm, "DSM GeoTIFF in the model's frame (pitlab dem)")->required()->check(CLI::ExistingFile);
  sub->add_option("-o,--output", a->out, "output GeoTIFF")->required();
  return [a]() {
    const OrientedImages oi = oriented_images(a->recon);
    const Raster dsm = read_geotiff(a->dsm);
    if (oi.frame.kind() == FrameKind::Unknown)
      throw InputError({(fs::path(a->recon) / "reconstruction.json").string()}, "the model is not georeferenced (run pitlab georef first)");
    if (dsm.frame != oi.frame)
      throw InputError({a->dsm}, fmt::format("the DSM is in {}, the model in {}", dsm.frame.to_string(), oi.frame.to_string()));
    const ColourRaster o = estimators::orthomosaic(dsm, oi.camera, oi.images);
    write_geotiff_rgba(a->out, o);
    std::size_t filled = 0;
    for (std::size_t k = 3; k < o.rgba.size(); k += 4) filled += o.rgba[k] != 0;
    fmt::print("ortho:   {} x {} cells of {} m, {:.1f} % coloured from {} images\nwrote:   {}\n", o.width, o.height, std::abs(o.transform.cell_width),
               100.0 * static_cast<double>(filled) / (static_cast<double>(o.width) * o.height), oi.images.size(), a->out);
    return 0;
  };
}

}  // namespace pitlab::cli
