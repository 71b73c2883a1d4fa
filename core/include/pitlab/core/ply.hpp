// PLY point clouds (Turk 1994; the format as written by CloudCompare, PDAL, Open3D and COLMAP).
//
// Reads ASCII, binary_little_endian and binary_big_endian files with properties of every PLY scalar
// type (char/int8 ... double/float64). Vertex properties map to PointCloud as:
//   x y z -> positions; nx ny nz -> normals; red green blue (or r g b / diffuse_*) -> colours;
//   everything else -> a scalar field of that name, remembering its storage type.
// Other elements (faces, edges) are skipped. The frame is read from a "comment pitlab_frame F" line
// (or taken from options when absent). Data is streamed in chunks, never loaded as one string.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "pitlab/core/point_cloud.hpp"

namespace pitlab {

enum class PlyFormat { Ascii, BinaryLittleEndian, BinaryBigEndian };
const char* to_string(PlyFormat f);

struct PlyProperty {
  std::string name;
  ValueType type = ValueType::Float32;
  bool is_list = false;
  ValueType list_count_type = ValueType::UInt8;
};

struct PlyElement {
  std::string name;
  std::size_t count = 0;
  std::vector<PlyProperty> properties;
};

struct PlyHeader {
  PlyFormat format = PlyFormat::BinaryLittleEndian;
  std::vector<std::string> comments;  // without the "comment " prefix
  std::vector<PlyElement> elements;
  std::size_t header_bytes = 0;       // offset of the first data byte
  std::size_t header_lines = 0;       // number of header lines, for ASCII line numbers
  const PlyElement* element(std::string_view name) const;
};

struct PlyWriteOptions {
  PlyFormat format = PlyFormat::BinaryLittleEndian;
  // Positions as float32 (smaller files, ~6 cm resolution at UTM northings). Default float64.
  bool positions_as_float = false;
  std::vector<std::string> comments;
};

PlyHeader read_ply_header(const std::filesystem::path& path);
PointCloud read_ply(const std::filesystem::path& path, const CloudReadOptions& options = {});
void write_ply(const std::filesystem::path& path, const PointCloud& cloud, const PlyWriteOptions& options = {});

}  // namespace pitlab
