// Point-cloud files by extension: .ply (see ply.hpp), .las (ASPRS LAS 1.0-1.4, las.hpp; .laz is
// refused: compressed), .csv (header line naming the columns),
// .xyz / .txt / .asc (whitespace or comma separated, optional header). Text formats record the frame
// in a "# frame: F" comment line.
//
// CSV/XYZ columns: x y z are required; nx ny nz (normals) and red green blue / r g b (0-255 colours)
// are recognised; any other named column becomes a scalar field. Header-less XYZ files name extra
// columns field3, field4, ... A CloudCompare-style "//X,Y,Z" header is accepted.
#pragma once

#include <filesystem>

#include "pitlab/core/ply.hpp"
#include "pitlab/core/point_cloud.hpp"

namespace pitlab {

enum class CloudFormat { Ply, Las, Csv, Xyz };
// Format from the file extension; throws InputError for an unknown extension.
CloudFormat cloud_format_of(const std::filesystem::path& path);

PointCloud read_cloud(const std::filesystem::path& path, const CloudReadOptions& options = {});
PointCloud read_csv_cloud(const std::filesystem::path& path, const CloudReadOptions& options = {});

struct CloudWriteOptions {
  bool ascii = false;               // PLY only: ASCII instead of binary little-endian
  bool positions_as_float = false;  // PLY only
};
void write_cloud(const std::filesystem::path& path, const PointCloud& cloud, const CloudWriteOptions& options = {});
// CSV with a header line (',' separated) or XYZ without one (' ' separated).
void write_csv_cloud(const std::filesystem::path& path, const PointCloud& cloud, bool header = true);

}  // namespace pitlab
