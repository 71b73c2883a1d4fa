#include "pitlab/core/raster_io.hpp"

#include <cpl_conv.h>
#include <cpl_error.h>
#include <gdal_priv.h>
#include <ogr_spatialref.h>

#include <cmath>
#include <fmt/format.h>
#include <memory>
#include <mutex>
#include <stdexcept>

#include "pitlab/core/atomic_file.hpp"
#include "pitlab/core/error.hpp"
#include "pitlab/core/text.hpp"

namespace pitlab {
namespace fs = std::filesystem;
namespace {

constexpr const char* kFrameKey = "PITLAB_FRAME";

void init_gdal() {
  static std::once_flag once;
  std::call_once(once, [] {
    GDALAllRegister();
    CPLSetErrorHandler(CPLQuietErrorHandler);  // errors are reported through CPLGetLastErrorMsg
  });
}

struct DatasetCloser {
  void operator()(GDALDataset* d) const { GDALClose(d); }
};
using Dataset = std::unique_ptr<GDALDataset, DatasetCloser>;

OGRSpatialReference srs_of(const Frame& frame) {
  OGRSpatialReference srs;
  srs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  OGRErr err = OGRERR_NONE;
  switch (frame.kind()) {
    case FrameKind::Utm:
    case FrameKind::Epsg: err = srs.importFromEPSG(frame.epsg()); break;
    case FrameKind::Wgs84: err = srs.importFromEPSG(4326); break;
    case FrameKind::LocalEnu: {
      const auto& a = frame.anchor();
      err = srs.importFromProj4(
          fmt::format("+proj=ortho +lat_0={:.12f} +lon_0={:.12f} +x_0=0 +y_0=0 +ellps=WGS84 +units=m +no_defs",
                      a.lat_deg, a.lon_deg)
              .c_str());
      break;
    }
    case FrameKind::Local:
      // An engineering CRS (OGC WKT LOCAL_CS) in metres, named as the grid is.
      err = srs.SetLocalCS(frame.local_name().c_str());
      if (err == OGRERR_NONE) err = srs.SetLinearUnits(SRS_UL_METER, 1.0);
      break;
    case FrameKind::Ecef:
      throw Error("a raster cannot be in the ECEF frame: convert it to ENU or UTM first");
    case FrameKind::Unknown: break;
  }
  if (err != OGRERR_NONE) throw Error(fmt::format("cannot build a CRS for frame {}", frame.to_string()));
  return srs;
}

Frame frame_of(const OGRSpatialReference& srs) {
  const char* auth = srs.GetAuthorityName(nullptr);
  const char* code = srs.GetAuthorityCode(nullptr);
  if (auth && code && std::string(auth) == "EPSG") {
    // WGS84 and UTM codes give those frames, any other code an Epsg frame through PROJ.
    if (const int c = std::atoi(code); c > 0) return Frame::epsg(c);
  }
  if (srs.IsLocal()) {
    // Another tool's engineering CRS: its name kept, with characters a frame name cannot hold
    // (brackets, quotes, commas) as '_'.
    std::string name = srs.GetAttrValue("LOCAL_CS") ? srs.GetAttrValue("LOCAL_CS") : "";
    for (char& c : name)
      if (!Frame::local_name_char(c)) c = '_';
    if (name.size() > 64) name.resize(64);
    return Frame::local(name.empty() ? "unnamed" : name);
  }
  int north = 0;
  if (const int zone = srs.GetUTMZone(&north); zone != 0) return Frame::utm(std::abs(zone), north != 0);
  const char* proj = srs.GetAttrValue("PROJECTION");
  if (proj && std::string(proj) == SRS_PT_ORTHOGRAPHIC)
    return Frame::enu({srs.GetNormProjParm(SRS_PP_LATITUDE_OF_ORIGIN, 0.0), srs.GetNormProjParm(SRS_PP_CENTRAL_MERIDIAN, 0.0), 0.0});
  throw std::invalid_argument("CRS has no EPSG code and is neither UTM, WGS84 nor a pitlab ENU frame");
}

// A new GeoTIFF at `temp` with its grid and CRS tagged (the CRS, plus pitlab's exact frame in
// PITLAB_FRAME), as read_geotiff reads them back; `file` names it in errors.
Dataset create_geotiff(const std::string& file, const fs::path& temp, int width, int height, int bands, GDALDataType type, const char* const* options,
                       const GeoTransform& t, const Frame& frame) {
  const OGRSpatialReference srs = srs_of(frame);
  GDALDriver* driver = GetGDALDriverManager()->GetDriverByName("GTiff");
  if (!driver) throw Error("GDAL has no GTiff driver");
  CPLErrorReset();
  Dataset ds(driver->Create(temp.c_str(), width, height, bands, type, const_cast<char**>(options)));
  if (!ds) throw Error(fmt::format("{}: cannot create: {}", file, CPLGetLastErrorMsg()));
  double gt[6] = {t.origin_x, t.cell_width, 0.0, t.origin_y, 0.0, t.cell_height};
  ds->SetGeoTransform(gt);
  if (frame.is_named()) {
    ds->SetSpatialRef(&srs);
    ds->SetMetadataItem(kFrameKey, frame.to_string().c_str());
  }
  return ds;
}

}  // namespace

Frame frame_of_wkt(const std::string& wkt) {
  init_gdal();
  OGRSpatialReference srs;
  if (srs.importFromWkt(wkt.c_str()) != OGRERR_NONE) throw std::invalid_argument("not a WKT coordinate reference system GDAL can read");
  srs.AutoIdentifyEPSG();
  return frame_of(srs);
}

std::string crs_wkt(const Frame& frame) {
  if (!frame.is_named()) return {};
  char* wkt = nullptr;
  srs_of(frame).exportToWkt(&wkt);
  std::string out = wkt ? wkt : "";
  CPLFree(wkt);
  return out;
}

bool is_geotiff_path(const fs::path& path) {
  const std::string e = lower_extension(path);
  return e == ".tif" || e == ".tiff";
}

Raster read_geotiff(const fs::path& path, const RasterReadOptions& options) {
  init_gdal();
  const std::string file = path.string();
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError({file}, "no such file");
  CPLErrorReset();
  Dataset ds(GDALDataset::Open(file.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY));
  if (!ds) {
    // GDAL names no reason for some files (an empty one): say what the file is instead.
    const std::string why = CPLGetLastErrorMsg();
    const auto size = fs::file_size(path, ec);
    throw InputError({file}, fmt::format("not a readable raster: {}",
                                         !why.empty() ? why
                                         : ec         ? std::string("GDAL cannot open it")
                                         : size == 0  ? std::string("the file is empty")
                                                      : fmt::format("GDAL recognises no raster format in its {} bytes", size)));
  }
  if (ds->GetRasterCount() < 1) throw InputError({file}, "raster has no bands");
  Raster r;
  r.width = ds->GetRasterXSize();
  r.height = ds->GetRasterYSize();
  double gt[6];
  if (ds->GetGeoTransform(gt) != CE_None) {
    if (!options.allow_missing_crs) throw InputError({file}, "raster has no geotransform");
  } else {
    if (gt[2] != 0.0 || gt[4] != 0.0) throw InputError({file}, "rotated geotransforms are not supported");
    r.transform = {gt[0], gt[3], gt[1], gt[5]};
  }
  const char* stored = ds->GetMetadataItem(kFrameKey);
  const OGRSpatialReference* srs = ds->GetSpatialRef();
  try {
    if (stored) r.frame = Frame::parse(stored);
    else if (srs && !srs->IsEmpty()) r.frame = frame_of(*srs);
    else if (!options.allow_missing_crs)
      throw InputError({file}, "GeoTIFF has no CRS (pixel positions cannot be placed on the ground)");
  } catch (const std::invalid_argument& e) {
    throw InputError({file, 0, 0, "CRS"}, e.what());
  }
  GDALRasterBand* band = ds->GetRasterBand(1);
  r.values.resize(static_cast<std::size_t>(r.width) * r.height);
  if (band->RasterIO(GF_Read, 0, 0, r.width, r.height, r.values.data(), r.width, r.height, GDT_Float64, 0, 0) != CE_None)
    throw InputError({file}, fmt::format("cannot read band 1: {}", CPLGetLastErrorMsg()));
  int has_nodata = 0;
  const double nodata = band->GetNoDataValue(&has_nodata);
  if (has_nodata && !std::isnan(nodata))
    for (double& v : r.values)
      if (v == nodata) v = std::nan("");
  return r;
}

void write_geotiff(const fs::path& path, const Raster& r) {
  init_gdal();
  const std::string file = path.string();
  if (r.width <= 0 || r.height <= 0 || r.values.size() != static_cast<std::size_t>(r.width) * r.height)
    throw Error(fmt::format("{}: raster size {}x{} does not match its {} values", file, r.width, r.height, r.values.size()));
  AtomicOutput out(path);
  {
    const char* options[] = {"COMPRESS=DEFLATE", "PREDICTOR=3", "TILED=YES", nullptr};
    const Dataset ds = create_geotiff(file, out.temp_path(), r.width, r.height, 1, GDT_Float64, options, r.transform, r.frame);
    GDALRasterBand* band = ds->GetRasterBand(1);
    band->SetNoDataValue(std::nan(""));
    if (band->RasterIO(GF_Write, 0, 0, r.width, r.height, const_cast<double*>(r.values.data()), r.width, r.height,
                       GDT_Float64, 0, 0) != CE_None)
      throw Error(fmt::format("{}: write failed: {}", file, CPLGetLastErrorMsg()));
  }  // closing the dataset flushes it
  out.commit();
}

void write_geotiff_rgba(const fs::path& path, const ColourRaster& r) {
  init_gdal();
  const std::string file = path.string();
  if (r.width <= 0 || r.height <= 0 || r.rgba.size() != 4 * static_cast<std::size_t>(r.width) * r.height)
    throw Error(fmt::format("{}: colour raster size {}x{} does not match its {} bytes", file, r.width, r.height, r.rgba.size()));
  AtomicOutput out(path);
  {
    const char* options[] = {"COMPRESS=DEFLATE", "TILED=YES", "PHOTOMETRIC=RGB", "ALPHA=YES", nullptr};
    const Dataset ds = create_geotiff(file, out.temp_path(), r.width, r.height, 4, GDT_Byte, options, r.transform, r.frame);
    // Pixel-interleaved buffer: band k starts at byte k, pixels 4 bytes apart, lines 4 w apart.
    int bands[4] = {1, 2, 3, 4};
    if (ds->RasterIO(GF_Write, 0, 0, r.width, r.height, const_cast<std::uint8_t*>(r.rgba.data()), r.width, r.height, GDT_Byte, 4, bands, 4,
                     4 * static_cast<GSpacing>(r.width), 1) != CE_None)
      throw Error(fmt::format("{}: write failed: {}", file, CPLGetLastErrorMsg()));
  }
  out.commit();
}

}  // namespace pitlab
