// ASPRS LAS point clouds (LAS Specification 1.4 R15, 2019; versions 1.0-1.4), the exchange format of
// Metashape, Pix4D, ODM, laser scanners and GIS. Debian 12 has no PDAL, libLAS or LASzip, so pitlab
// reads and writes the uncompressed format itself (LAZ, LASzip's compression, is refused with a
// message saying so).
//
// Reading: point data record formats 0-10 (their extra bytes skipped). Coordinates are the records'
// int32 x, y, z times the header's scale plus its offset (metres, or degrees for a geographic CRS).
// Fields: "intensity" (uint16), "classification" (the ASPRS class: 2 ground, 6 building, ...),
// "return_number", "number_of_returns", "gps_time" (formats with it); colours (formats 2, 3, 5, 7,
// 8, 10) from 16-bit to 8-bit (value / 257), unless every value is below 256 (writers that store
// 8-bit values as they are). The frame: pitlab's own VLR (user "pitlab", record 1, the frame's text,
// as write_las writes it) first, else the OGC WKT VLR (LASF_Projection 2112), else the GeoTIFF key
// directory (LASF_Projection 34735: ProjectedCSTypeGeoKey 3072 or GeographicTypeGeoKey 2048, an
// EPSG code), through GDAL for the WKT (raster_io.hpp frame_of_wkt) and Frame::epsg for a code; none: the options'
// default frame. Errors name the file and the field or point record: a signature other than
// "LASF", a version outside 1.0-1.4, a header, VLR or point block that does not fit the file, a
// point format or record length the format does not allow, a scale that is not finite and > 0.
//
// Writing: LAS 1.2, point format 0 (2 with colours), the widest read; scale 0.1 mm (1e-9 degrees in
// WGS84), offsets at the cloud's minimum; "intensity" and "classification" fields go into their
// record fields (rounded and clamped to their types); other fields, normals and float64 precision
// beyond the scale are not kept (PLY keeps them). The frame as pitlab's VLR and as WKT (VLR 2112),
// and for UTM and WGS84 as the GeoTIFF key directory too (EPSG codes), so that other software
// reads it.
#pragma once

#include <filesystem>

#include "pitlab/core/point_cloud.hpp"

namespace pitlab {

PointCloud read_las(const std::filesystem::path& path, const CloudReadOptions& options = {});
void write_las(const std::filesystem::path& path, const PointCloud& cloud);

}  // namespace pitlab
