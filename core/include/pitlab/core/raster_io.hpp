// GeoTIFF rasters through GDAL, with a CRS that QGIS and other GIS place correctly:
//   Utm    -> EPSG:326zz / 327zz
//   Wgs84  -> EPSG:4326 (longitude/latitude order)
//   LocalEnu -> an orthographic projection centred on the anchor (EPSG method 9840, PROJ "ortho"
//              on the WGS84 ellipsoid). Its easting/northing equal the ENU east/north of points on the
//              ellipsoid exactly (the formulas of EPSG methods 9837 and 9840 coincide at h = 0) and
//              differ by about h * d / R for a point at height h and distance d from the anchor
//              (< 0.02 m at 1 km and 100 m). The exact ENU frame is also stored in the GDAL
//              metadata item PITLAB_FRAME, which pitlab reads back.
// Values are written as Float64 with NaN as nodata, DEFLATE-compressed and tiled.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include "pitlab/core/raster.hpp"

namespace pitlab {

struct RasterReadOptions {
  // A GeoTIFF without a CRS is an error unless this is set (the raster then has an Unknown frame).
  bool allow_missing_crs = false;
};

Raster read_geotiff(const std::filesystem::path& path, const RasterReadOptions& options = {});
// True for a .tif / .tiff name (any case): where an option takes a polygon or a raster.
bool is_geotiff_path(const std::filesystem::path& path);
// Throws pitlab::Error for a raster whose frame is ECEF (not a map projection) or whose size does
// not match its values.
void write_geotiff(const std::filesystem::path& path, const Raster& raster);

// An 8-bit colour image on a raster grid (e.g. an orthomosaic): red, green, blue and alpha bands
// (alpha 0 where there is no data), row-major like Raster::values, same CRS tagging as above.
struct ColourRaster {
  int width = 0, height = 0;
  GeoTransform transform;
  Frame frame;
  std::vector<std::uint8_t> rgba;  // 4 per cell
};
void write_geotiff_rgba(const std::filesystem::path& path, const ColourRaster& image);

// OGC WKT of the CRS a raster in `frame` is tagged with (empty for Unknown).
std::string crs_wkt(const Frame& frame);
// The pitlab frame of a CRS given as OGC WKT (through GDAL's OGR): a CRS with an EPSG code as
// Frame::epsg gives it (UTM and WGS84 codes their own frames, any other an Epsg frame), any UTM
// projection, pitlab's own ENU (an orthographic projection at the anchor, as crs_wkt writes it).
// Throws std::invalid_argument naming what it is otherwise. (An EPSG code alone: Frame::epsg.)
Frame frame_of_wkt(const std::string& wkt);

}  // namespace pitlab
