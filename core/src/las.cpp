#include "pitlab/core/las.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "pitlab/core/atomic_file.hpp"
#include "pitlab/core/error.hpp"
#include "pitlab/core/raster_io.hpp"
#include "pitlab/core/text.hpp"

namespace pitlab {
namespace fs = std::filesystem;
namespace {

// Little-endian reads at a byte offset (LAS is little-endian throughout).
template <typename T>
T get(const std::string& b, std::size_t at) {
  T v;
  std::memcpy(&v, b.data() + at, sizeof v);
  return v;
}
template <typename T>
void put(std::string& b, std::size_t at, T v) {
  std::memcpy(b.data() + at, &v, sizeof v);
}
template <typename T>
void append(std::string& b, T v) {
  b.append(reinterpret_cast<const char*>(&v), sizeof v);
}
void append_text(std::string& b, const std::string& s, std::size_t width) {
  std::string t = s.substr(0, width);
  t.resize(width, '\0');
  b += t;
}

// The minimum record length of each point data record format (LAS 1.4 R15, tables 7-17).
constexpr std::array<int, 11> kRecordLength{20, 28, 26, 34, 57, 63, 30, 36, 38, 59, 67};
// Offset of the RGB triple (-1: none) and of the GPS time (-1: none) per format.
constexpr std::array<int, 11> kRgbAt{-1, -1, 20, 28, -1, 28, -1, 30, 30, -1, 30};
constexpr std::array<int, 11> kGpsAt{-1, 20, -1, 20, 20, 20, 22, 22, 22, 22, 22};

struct Vlr {
  std::string user;
  int record = 0;
  std::string data;
};

std::string trimmed(const std::string& s) { return s.substr(0, s.find('\0')); }

Frame frame_from_vlrs(const std::vector<Vlr>& vlrs, const std::string& file) {
  auto find = [&](const char* user, int record) -> const Vlr* {
    for (const Vlr& v : vlrs)
      if (v.user == user && v.record == record) return &v;
    return nullptr;
  };
  try {
    if (const Vlr* v = find("pitlab", 1)) return Frame::parse(trimmed(v->data), Location{file, 0, 0, "VLR pitlab/1"});
    if (const Vlr* v = find("LASF_Projection", 2112)) return frame_of_wkt(trimmed(v->data));
    if (const Vlr* v = find("LASF_Projection", 34735)) {
      // GeoKeyDirectoryTag: 4 uint16 of header (version, revision, minor, key count), then per key
      // (id, location, count, value); location 0: the value is the key's value itself.
      const std::string& d = v->data;
      if (d.size() < 8) throw std::invalid_argument("GeoKeyDirectory shorter than its header");
      const std::size_t keys = get<std::uint16_t>(d, 6);
      if (d.size() < 8 + 8 * keys) throw std::invalid_argument("GeoKeyDirectory shorter than its keys");
      int projected = 0, geographic = 0;
      for (std::size_t k = 0; k < keys; ++k) {
        const std::size_t at = 8 + 8 * k;
        const auto id = get<std::uint16_t>(d, at), location = get<std::uint16_t>(d, at + 2), value = get<std::uint16_t>(d, at + 6);
        if (location != 0) continue;
        if (id == 3072) projected = value;
        if (id == 2048) geographic = value;
      }
      if (projected != 0 && projected != 32767) return Frame::epsg(projected);
      if (geographic != 0 && geographic != 32767) return Frame::epsg(geographic);
      throw std::invalid_argument("GeoKeyDirectory names no EPSG code (ProjectedCSTypeGeoKey or GeographicTypeGeoKey)");
    }
  } catch (const std::invalid_argument& e) {
    throw InputError({file, 0, 0, "CRS"}, e.what());
  }
  return Frame{};
}

}  // namespace

PointCloud read_las(const fs::path& path, const CloudReadOptions& options) {
  const std::string file = path.string();
  if (!fs::exists(path)) throw InputError({file}, "no such file");
  const std::string b = read_file(path);
  auto need = [&](std::size_t end, const std::string& what) {
    if (end > b.size()) throw InputError({file, 0, 0, what}, fmt::format("the file ends at byte {} where {} needs {}", b.size(), what, end));
  };
  if (b.compare(0, 4, "LASF") != 0) throw InputError({file}, "not a LAS file (no 'LASF' signature)");
  need(227, "the header");
  const int major = get<std::uint8_t>(b, 24), minor = get<std::uint8_t>(b, 25);
  if (major != 1 || minor > 4) throw InputError({file, 0, 0, "header"}, fmt::format("LAS version {}.{} (1.0-1.4 are read)", major, minor));
  const std::size_t header_size = get<std::uint16_t>(b, 94);
  const std::size_t min_header = minor >= 4 ? 375 : minor == 3 ? 235 : 227;
  if (header_size < min_header) throw InputError({file, 0, 0, "header"}, fmt::format("header size {} < {} for LAS 1.{}", header_size, min_header, minor));
  need(header_size, "the header");
  const std::size_t point_offset = get<std::uint32_t>(b, 96);
  const std::size_t vlr_count = get<std::uint32_t>(b, 100);
  const int raw_format = get<std::uint8_t>(b, 104);
  if (raw_format & 0xC0)
    throw InputError({file, 0, 0, "point format"}, "compressed (LAZ): pitlab reads uncompressed LAS only (LASzip is not in Debian 12); export LAS");
  const int format = raw_format;
  if (format > 10) throw InputError({file, 0, 0, "point format"}, fmt::format("point data record format {} (0-10 are defined)", format));
  const std::size_t record_length = get<std::uint16_t>(b, 105);
  if (record_length < static_cast<std::size_t>(kRecordLength[static_cast<std::size_t>(format)]))
    throw InputError({file, 0, 0, "point record length"},
                     fmt::format("{} bytes, under the {} of point format {}", record_length, kRecordLength[static_cast<std::size_t>(format)], format));
  std::uint64_t count = get<std::uint32_t>(b, 107);
  if (minor >= 4 && (count == 0 || format >= 6)) count = get<std::uint64_t>(b, 247);
  const Eigen::Vector3d scale(get<double>(b, 131), get<double>(b, 139), get<double>(b, 147));
  const Eigen::Vector3d offset(get<double>(b, 155), get<double>(b, 163), get<double>(b, 171));
  if (!(scale.array() > 0).all() || !scale.allFinite() || !offset.allFinite())
    throw InputError({file, 0, 0, "header"}, fmt::format("scale ({}, {}, {}) and offset must be finite, the scale > 0", scale.x(), scale.y(), scale.z()));
  // Variable length records, between the header and the points.
  std::vector<Vlr> vlrs;
  std::size_t at = header_size;
  for (std::size_t v = 0; v < vlr_count; ++v) {
    need(at + 54, fmt::format("VLR {}", v + 1));
    Vlr r{trimmed(b.substr(at + 2, 16)), get<std::uint16_t>(b, at + 18), {}};
    const std::size_t length = get<std::uint16_t>(b, at + 20);
    need(at + 54 + length, fmt::format("VLR {}", v + 1));
    r.data = b.substr(at + 54, length);
    vlrs.push_back(std::move(r));
    at += 54 + length;
  }
  if (point_offset < at) throw InputError({file, 0, 0, "header"}, fmt::format("the points start at byte {}, inside the VLRs (which end at {})", point_offset, at));
  if (count > (b.size() - std::min(b.size(), point_offset)) / record_length)
    throw InputError({file, 0, 0, "point records"},
                     fmt::format("the header declares {} points of {} bytes from byte {}, the file holds {}", count, record_length, point_offset,
                                 (b.size() - std::min(b.size(), point_offset)) / record_length));
  // LAS 1.4's extended VLRs (after the points) may hold the WKT.
  if (minor >= 4) {
    std::uint64_t evlr_at = get<std::uint64_t>(b, 235);
    const std::uint32_t evlrs = get<std::uint32_t>(b, 243);
    for (std::uint32_t v = 0; v < evlrs && evlr_at + 60 <= b.size(); ++v) {
      Vlr r{trimmed(b.substr(evlr_at + 2, 16)), get<std::uint16_t>(b, evlr_at + 18), {}};
      const std::uint64_t length = get<std::uint64_t>(b, evlr_at + 20);
      if (length > b.size() - evlr_at - 60) throw InputError({file, 0, 0, fmt::format("EVLR {}", v + 1)}, "runs past the end of the file");
      r.data = b.substr(evlr_at + 60, length);
      vlrs.push_back(std::move(r));
      evlr_at += 60 + length;
    }
  }

  PointCloud cloud;
  const Frame tagged = frame_from_vlrs(vlrs, file);
  cloud.frame = tagged.is_named() ? tagged : options.default_frame;
  const std::size_t n = count;
  cloud.positions.reserve(n);
  const int rgb_at = kRgbAt[static_cast<std::size_t>(format)], gps_at = kGpsAt[static_cast<std::size_t>(format)];
  const bool extended = format >= 6;
  ScalarField intensity{"intensity", {}, ValueType::UInt16}, cls{"classification", {}, ValueType::UInt8};
  ScalarField ret{"return_number", {}, ValueType::UInt8}, rets{"number_of_returns", {}, ValueType::UInt8}, gps{"gps_time", {}, ValueType::Float64};
  std::vector<std::array<std::uint16_t, 3>> rgb16;
  std::size_t dropped = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t r = point_offset + i * record_length;
    const Eigen::Vector3d p(get<std::int32_t>(b, r) * scale.x() + offset.x(), get<std::int32_t>(b, r + 4) * scale.y() + offset.y(),
                            get<std::int32_t>(b, r + 8) * scale.z() + offset.z());
    if (!p.allFinite()) {
      if (!options.drop_invalid) throw InputError({file, 0, 0, fmt::format("point {}", i)}, "coordinate is not finite");
      ++dropped;
      continue;
    }
    cloud.positions.push_back(p);
    intensity.values.push_back(get<std::uint16_t>(b, r + 12));
    const std::uint8_t returns = get<std::uint8_t>(b, r + 14);
    ret.values.push_back(extended ? (returns & 0x0F) : (returns & 0x07));
    rets.values.push_back(extended ? (returns >> 4) : ((returns >> 3) & 0x07));
    cls.values.push_back(extended ? get<std::uint8_t>(b, r + 16) : (get<std::uint8_t>(b, r + 15) & 0x1F));
    if (gps_at >= 0) gps.values.push_back(get<double>(b, r + static_cast<std::size_t>(gps_at)));
    if (rgb_at >= 0) {
      const std::size_t c = r + static_cast<std::size_t>(rgb_at);
      rgb16.push_back({get<std::uint16_t>(b, c), get<std::uint16_t>(b, c + 2), get<std::uint16_t>(b, c + 4)});
    }
  }
  if (cloud.positions.empty()) throw InputError({file}, n == 0 ? "the file holds no points" : "no point has finite coordinates");
  cloud.fields.push_back(std::move(intensity));
  cloud.fields.push_back(std::move(cls));
  cloud.fields.push_back(std::move(ret));
  cloud.fields.push_back(std::move(rets));
  if (gps_at >= 0) cloud.fields.push_back(std::move(gps));
  if (rgb_at >= 0) {
    // 16-bit colours (the specification), unless every value fits 8 bits (some writers store those).
    bool eight = true;
    for (const auto& c : rgb16) eight = eight && c[0] < 256 && c[1] < 256 && c[2] < 256;
    cloud.colors.reserve(rgb16.size());
    for (const auto& c : rgb16) {
      auto to8 = [eight](std::uint16_t v) { return static_cast<std::uint8_t>(eight ? v : (v + 128) / 257); };
      cloud.colors.push_back({to8(c[0]), to8(c[1]), to8(c[2])});
    }
  }
  if (dropped > 0) std::fprintf(stderr, "%s: %zu points with non-finite coordinates dropped\n", file.c_str(), dropped);
  cloud.check();
  return cloud;
}

void write_las(const fs::path& path, const PointCloud& cloud) {
  const std::string file = path.string();
  if (cloud.empty()) throw Error(fmt::format("{}: a LAS file of no points", file));
  Bounds3 box;
  for (const auto& p : cloud.positions) {
    if (!p.allFinite()) throw Error(fmt::format("{}: a point with a non-finite coordinate", file));
    box.extend(p);
  }
  const bool degrees = cloud.frame.is_geographic();
  const Eigen::Vector3d scale = degrees ? Eigen::Vector3d(1e-9, 1e-9, 1e-4) : Eigen::Vector3d::Constant(1e-4);
  const Eigen::Vector3d offset = box.min.array().floor();
  const Eigen::Vector3d span = ((box.max - offset).array() / scale.array()).matrix();
  if (span.maxCoeff() > std::numeric_limits<std::int32_t>::max())
    throw Error(fmt::format("{}: the cloud spans more than LAS's int32 coordinates hold at {} m", file, scale.x()));
  const int format = cloud.has_colors() ? 2 : 0;
  const std::size_t record = static_cast<std::size_t>(kRecordLength[static_cast<std::size_t>(format)]);

  std::vector<Vlr> vlrs;
  if (cloud.frame.is_named()) {
    vlrs.push_back({"pitlab", 1, cloud.frame.to_string() + '\0'});
    if (cloud.frame.kind() != FrameKind::Ecef) vlrs.push_back({"LASF_Projection", 2112, crs_wkt(cloud.frame) + '\0'});
    const int epsg = cloud.frame.kind() == FrameKind::Wgs84 ? 4326 : cloud.frame.epsg();
    if (cloud.frame.kind() != FrameKind::Ecef && epsg > 0 && epsg <= 65535) {
      std::string keys;
      const std::uint16_t head[4] = {1, 1, 0, 2};
      for (auto v : head) append(keys, v);
      // GTModelTypeGeoKey (1024): 1 projected, 2 geographic; then the EPSG code.
      const std::uint16_t model[4] = {1024, 0, 1, static_cast<std::uint16_t>(degrees ? 2 : 1)};
      const std::uint16_t code[4] = {static_cast<std::uint16_t>(degrees ? 2048 : 3072), 0, 1,
                                     static_cast<std::uint16_t>(epsg)};
      for (auto v : model) append(keys, v);
      for (auto v : code) append(keys, v);
      vlrs.push_back({"LASF_Projection", 34735, keys});
    }
  }
  std::string out;
  out.reserve(227 + cloud.size() * record + 4096);
  out += "LASF";
  append<std::uint16_t>(out, 0);  // file source id
  append<std::uint16_t>(out, 0);  // global encoding
  out.append(16, '\0');           // project GUID
  append<std::uint8_t>(out, 1);
  append<std::uint8_t>(out, 2);
  append_text(out, "pitlab", 32);
  append_text(out, "pitlab write_las", 32);
  append<std::uint16_t>(out, 1);     // day of year
  append<std::uint16_t>(out, 2026);  // year
  append<std::uint16_t>(out, 227);
  std::size_t vlr_bytes = 0;
  for (const Vlr& v : vlrs) vlr_bytes += 54 + v.data.size();
  append<std::uint32_t>(out, static_cast<std::uint32_t>(227 + vlr_bytes));
  append<std::uint32_t>(out, static_cast<std::uint32_t>(vlrs.size()));
  append<std::uint8_t>(out, static_cast<std::uint8_t>(format));
  append<std::uint16_t>(out, static_cast<std::uint16_t>(record));
  if (cloud.size() > std::numeric_limits<std::uint32_t>::max()) throw Error(fmt::format("{}: more points than LAS 1.2 counts", file));
  append<std::uint32_t>(out, static_cast<std::uint32_t>(cloud.size()));
  append<std::uint32_t>(out, static_cast<std::uint32_t>(cloud.size()));  // all first returns
  for (int k = 0; k < 4; ++k) append<std::uint32_t>(out, 0);
  for (int k = 0; k < 3; ++k) append<double>(out, scale(k));
  for (int k = 0; k < 3; ++k) append<double>(out, offset(k));
  for (int k = 0; k < 3; ++k) append<double>(out, box.max(k)), append<double>(out, box.min(k));
  for (const Vlr& v : vlrs) {
    if (v.data.size() > 65535) throw Error(fmt::format("{}: a VLR of {} bytes", file, v.data.size()));
    append<std::uint16_t>(out, 0);
    append_text(out, v.user, 16);
    append<std::uint16_t>(out, static_cast<std::uint16_t>(v.record));
    append<std::uint16_t>(out, static_cast<std::uint16_t>(v.data.size()));
    append_text(out, v.user == "pitlab" ? "pitlab frame" : v.record == 2112 ? "OGC WKT" : "GeoKeyDirectoryTag", 32);
    out += v.data;
  }
  const ScalarField* intensity = cloud.field("intensity");
  const ScalarField* cls = cloud.field("classification");
  auto clamp_to = [](double v, double hi) { return std::isfinite(v) ? std::clamp(std::round(v), 0.0, hi) : 0.0; };
  std::string rec(record, '\0');
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    std::fill(rec.begin(), rec.end(), '\0');
    for (int k = 0; k < 3; ++k)
      put<std::int32_t>(rec, 4 * static_cast<std::size_t>(k), static_cast<std::int32_t>(std::llround((cloud.positions[i](k) - offset(k)) / scale(k))));
    if (intensity) put<std::uint16_t>(rec, 12, static_cast<std::uint16_t>(clamp_to(intensity->values[i], 65535)));
    put<std::uint8_t>(rec, 14, 0x09);  // return 1 of 1
    if (cls) put<std::uint8_t>(rec, 15, static_cast<std::uint8_t>(clamp_to(cls->values[i], 31)));
    if (format == 2) {
      const Rgb8& c = cloud.colors[i];
      put<std::uint16_t>(rec, 20, static_cast<std::uint16_t>(c.r * 257));
      put<std::uint16_t>(rec, 22, static_cast<std::uint16_t>(c.g * 257));
      put<std::uint16_t>(rec, 24, static_cast<std::uint16_t>(c.b * 257));
    }
    out += rec;
  }
  AtomicOutput target(path);
  std::FILE* f = std::fopen(target.temp_path().c_str(), "wb");
  if (!f) throw Error(fmt::format("{}: cannot write", file));
  const bool ok = std::fwrite(out.data(), 1, out.size(), f) == out.size();
  if (std::fclose(f) != 0 || !ok) throw Error(fmt::format("{}: write failed", file));
  target.commit();
}

}  // namespace pitlab
