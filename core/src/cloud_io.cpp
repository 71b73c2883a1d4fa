#include "pitlab/core/cloud_io.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fmt/format.h>
#include <stdexcept>

#include "pitlab/core/atomic_file.hpp"
#include "pitlab/core/csv.hpp"
#include "pitlab/core/error.hpp"
#include "pitlab/core/las.hpp"
#include "pitlab/core/text.hpp"

namespace pitlab {
namespace fs = std::filesystem;
namespace {


bool looks_numeric(std::string_view s) {
  double v;
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  return !s.empty() && p == s.data() + s.size() && ec == std::errc();
}

enum class Col { X, Y, Z, NX, NY, NZ, R, G, B, Field };

Col column_of(const std::string& name) {
  static const std::pair<const char*, Col> names[] = {
      {"x", Col::X},     {"y", Col::Y},   {"z", Col::Z},     {"nx", Col::NX},     {"ny", Col::NY},
      {"nz", Col::NZ},   {"red", Col::R}, {"green", Col::G}, {"blue", Col::B},    {"r", Col::R},
      {"g", Col::G},     {"b", Col::B}};
  for (const auto& [n, c] : names)
    if (name == n) return c;
  return Col::Field;
}

}  // namespace

CloudFormat cloud_format_of(const fs::path& path) {
  const std::string ext = lower_extension(path);
  if (ext == ".ply") return CloudFormat::Ply;
  if (ext == ".csv") return CloudFormat::Csv;
  if (ext == ".xyz" || ext == ".txt" || ext == ".asc") return CloudFormat::Xyz;
  if (ext == ".las") return CloudFormat::Las;
  if (ext == ".laz")
    throw InputError({path.string()}, "LAZ is LASzip-compressed, which pitlab cannot read (LASzip is not in Debian 12): export LAS");
  throw InputError({path.string()}, fmt::format("unknown point-cloud extension '{}' (expected .ply, .las, .csv, .xyz, .txt)",
                                                path.extension().string()));
}

PointCloud read_cloud(const fs::path& path, const CloudReadOptions& options) {
  switch (cloud_format_of(path)) {
    case CloudFormat::Ply: return read_ply(path, options);
    case CloudFormat::Las: return read_las(path, options);
    default: return read_csv_cloud(path, options);
  }
}

PointCloud read_csv_cloud(const fs::path& path, const CloudReadOptions& options) {
  CsvReader csv(path, cloud_format_of(path) == CloudFormat::Csv ? ',' : 0);
  PointCloud cloud;
  cloud.frame = options.default_frame;
  if (!csv.next()) throw InputError({path.string()}, "file has no data lines");

  // Header: a first line whose first field is not a number (CloudCompare writes "//X,Y,Z,...").
  std::vector<std::string> names;
  const bool has_header = !looks_numeric(csv.fields()[0]);
  if (has_header) {
    for (auto f : csv.fields()) {
      std::string n = to_lower(f);
      if (n.starts_with("//")) n.erase(0, 2);
      names.push_back(n);
    }
  } else {
    for (std::size_t i = 0; i < csv.fields().size(); ++i)
      names.push_back(i < 3 ? std::string(1, "xyz"[i]) : fmt::format("field{}", i));
  }
  const std::string frame_text = comment_value(csv.comments(), "frame");
  if (!frame_text.empty()) cloud.frame = Frame::parse(frame_text, {path.string(), 0, 0, "comment 'frame'"});

  std::vector<Col> cols;
  std::vector<std::size_t> field_of(names.size(), 0);
  int xyz = 0, nrm = 0, rgb = 0;
  for (std::size_t i = 0; i < names.size(); ++i) {
    Col c = column_of(names[i]);
    if (std::count(names.begin(), names.end(), names[i]) > 1)
      throw InputError({path.string(), csv.line(), 0, fmt::format("column '{}'", names[i])}, "column appears twice");
    if (c <= Col::Z) ++xyz;
    else if (c <= Col::NZ) ++nrm;
    else if (c <= Col::B) ++rgb;
    cols.push_back(c);
  }
  if (xyz != 3) throw InputError({path.string(), csv.line()}, "header must name columns x, y and z");
  for (std::size_t i = 0; i < names.size(); ++i) {
    if ((cols[i] >= Col::NX && cols[i] <= Col::NZ && nrm != 3) || (cols[i] >= Col::R && cols[i] <= Col::B && rgb != 3))
      cols[i] = Col::Field;  // an incomplete triple stays a plain field
    if (cols[i] == Col::Field) {
      field_of[i] = cloud.fields.size();
      cloud.fields.push_back({names[i], {}, ValueType::Float64});
    }
  }
  const bool has_normals = nrm == 3, has_colors = rgb == 3;

  std::size_t dropped = 0;
  bool have_row = !has_header;
  while (have_row || csv.next()) {
    have_row = false;
    const auto& f = csv.fields();
    if (f.size() != names.size())
      throw InputError(csv.where(0), fmt::format("expected {} fields, found {}", names.size(), f.size()));
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    Eigen::Vector3f n = Eigen::Vector3f::Zero();
    Rgb8 rgb8;
    const std::size_t index = cloud.positions.size();
    // 8-bit colours: a value outside 0-255 is another convention (16-bit, or 0-1 floats scaled
    // otherwise) that clamping would turn into wrong colours without a word.
    auto colour = [&](double v, std::size_t i) {
      if (!(v >= 0.0 && v <= 255.0))
        throw InputError(csv.where(i, "column '" + names[i] + "'"), fmt::format("colour {} is outside 0-255 (8-bit colours)", v));
      return static_cast<std::uint8_t>(std::lround(v));
    };
    for (std::size_t i = 0; i < f.size(); ++i) {
      const double v = csv.number(i, names[i]);
      switch (cols[i]) {
        case Col::X: p.x() = v; break;
        case Col::Y: p.y() = v; break;
        case Col::Z: p.z() = v; break;
        case Col::NX: n.x() = static_cast<float>(v); break;
        case Col::NY: n.y() = static_cast<float>(v); break;
        case Col::NZ: n.z() = static_cast<float>(v); break;
        case Col::R: rgb8.r = colour(v, i); break;
        case Col::G: rgb8.g = colour(v, i); break;
        case Col::B: rgb8.b = colour(v, i); break;
        case Col::Field: cloud.fields[field_of[i]].values.push_back(v); break;
      }
    }
    if (!p.allFinite()) {
      if (!options.drop_invalid)
        throw InputError(csv.where(0, fmt::format("point {}", index + dropped)),
                         "coordinate is NaN or infinite (pass --drop-invalid to skip such points)");
      ++dropped;
      for (auto& fl : cloud.fields) fl.values.pop_back();
      continue;
    }
    cloud.positions.push_back(p);
    if (has_normals) cloud.normals.push_back(n);
    if (has_colors) cloud.colors.push_back(rgb8);
  }
  // As an empty file is: a cloud of no points is no survey (issue 28: a header alone read as 0 points).
  if (cloud.positions.empty())
    throw InputError({path.string()}, dropped ? fmt::format("no points: all {} have a NaN or infinite coordinate", dropped) : "a header and no points");
  if (dropped) spdlog::warn("{}: dropped {} points with NaN or infinite coordinates", path.string(), dropped);
  return cloud;
}

void write_csv_cloud(const fs::path& path, const PointCloud& cloud, bool header) {
  cloud.check();
  const char sep = header ? ',' : ' ';
  AtomicOutput file(path);
  std::FILE* f = std::fopen(file.temp_path().c_str(), "wb");
  if (!f) throw Error(fmt::format("{}: cannot open for writing", path.string()));
  bool ok = true;
  fmt::memory_buffer buf;  // flushed every ~4 MB: the file is streamed, never held whole
  auto out = std::back_inserter(buf);
  fmt::format_to(out, "# frame: {}\n", cloud.frame.to_string());
  if (header) {
    fmt::format_to(out, "x,y,z");
    if (cloud.has_normals()) fmt::format_to(out, ",nx,ny,nz");
    if (cloud.has_colors()) fmt::format_to(out, ",red,green,blue");
    for (const auto& f : cloud.fields) fmt::format_to(out, ",{}", f.name);
    fmt::format_to(out, "\n");
  }
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const auto& p = cloud.positions[i];
    fmt::format_to(out, "{}{}{}{}{}", p.x(), sep, p.y(), sep, p.z());
    if (cloud.has_normals()) {
      const auto& n = cloud.normals[i];
      fmt::format_to(out, "{}{}{}{}{}{}", sep, n.x(), sep, n.y(), sep, n.z());
    }
    if (cloud.has_colors()) {
      const auto& c = cloud.colors[i];
      fmt::format_to(out, "{}{}{}{}{}{}", sep, c.r, sep, c.g, sep, c.b);
    }
    for (const auto& fl : cloud.fields) fmt::format_to(out, "{}{}", sep, fl.values[i]);
    buf.push_back('\n');
    if (buf.size() > (1u << 22)) {
      ok = ok && std::fwrite(buf.data(), 1, buf.size(), f) == buf.size();
      buf.clear();
    }
  }
  ok = ok && std::fwrite(buf.data(), 1, buf.size(), f) == buf.size();
  if (std::fclose(f) != 0 || !ok) throw Error(fmt::format("{}: write failed", path.string()));
  file.commit();
}

void write_cloud(const fs::path& path, const PointCloud& cloud, const CloudWriteOptions& options) {
  switch (cloud_format_of(path)) {
    case CloudFormat::Ply: {
      PlyWriteOptions o;
      o.format = options.ascii ? PlyFormat::Ascii : PlyFormat::BinaryLittleEndian;
      o.positions_as_float = options.positions_as_float;
      return write_ply(path, cloud, o);
    }
    case CloudFormat::Las: return write_las(path, cloud);
    case CloudFormat::Csv: return write_csv_cloud(path, cloud, true);
    case CloudFormat::Xyz: return write_csv_cloud(path, cloud, false);
  }
}

}  // namespace pitlab
