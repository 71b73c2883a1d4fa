#include "pitlab/core/ply.hpp"

#include <spdlog/spdlog.h>
#include <sys/mman.h>
#include <sys/stat.h>

#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <algorithm>
#include <cstring>
#include <limits>
#include <type_traits>
#include <fmt/format.h>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "pitlab/core/atomic_file.hpp"
#include "pitlab/core/error.hpp"
#include "pitlab/core/text.hpp"

namespace pitlab {
namespace fs = std::filesystem;
namespace {

// Records decoded per pass: 8192 records of up to ~50 bytes keep the staging buffer in L2 cache and
// small enough that its first-touch page faults do not matter.
constexpr std::size_t kChunkRecords = 1 << 13;
constexpr const char* kFrameComment = "pitlab_frame ";

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

// The next whitespace-separated token of an ASCII PLY line from `pos` (empty at the line's end);
// `pos` moves past it.
std::string_view next_token(std::string_view s, std::size_t& pos) {
  auto blank = [](char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; };
  while (pos < s.size() && blank(s[pos])) ++pos;
  const std::size_t start = pos;
  while (pos < s.size() && !blank(s[pos])) ++pos;
  return s.substr(start, pos - start);
}

File open_for_reading(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError({path.string()}, "no such file");
  if (fs::is_directory(path, ec)) throw InputError({path.string()}, "is a directory, not a file");
  File f(std::fopen(path.c_str(), "rb"));
  if (!f) throw InputError({path.string()}, fmt::format("cannot open: {}", std::strerror(errno)));
  return f;
}

std::optional<ValueType> parse_type(std::string_view s) {
  if (s == "char" || s == "int8") return ValueType::Int8;
  if (s == "uchar" || s == "uint8") return ValueType::UInt8;
  if (s == "short" || s == "int16") return ValueType::Int16;
  if (s == "ushort" || s == "uint16") return ValueType::UInt16;
  if (s == "int" || s == "int32") return ValueType::Int32;
  if (s == "uint" || s == "uint32") return ValueType::UInt32;
  if (s == "float" || s == "float32") return ValueType::Float32;
  if (s == "double" || s == "float64") return ValueType::Float64;
  return std::nullopt;
}

std::vector<std::string_view> split_ws(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t' || s[i] == '\r')) ++i;
    std::size_t j = i;
    while (j < s.size() && s[j] != ' ' && s[j] != '\t' && s[j] != '\r') ++j;
    if (j > i) out.push_back(s.substr(i, j - i));
    i = j;
  }
  return out;
}

// Reads one header line (up to '\n'); false at end of file.
bool read_line(std::FILE* f, std::string& line, std::size_t& bytes) {
  line.clear();
  int c;
  while ((c = std::getc(f)) != EOF) {
    ++bytes;
    if (c == '\n') return true;
    line += static_cast<char>(c);
    if (line.size() > 65536) return true;  // not a PLY header line; the caller rejects it
  }
  return !line.empty();
}

PlyHeader parse_header(std::FILE* f, const std::string& file) {
  PlyHeader h;
  std::string line;
  std::size_t bytes = 0;
  auto fail = [&](const std::string& msg) -> InputError { return InputError({file, h.header_lines}, msg); };
  if (!read_line(f, line, bytes) || (++h.header_lines, line != "ply" && line != "ply\r"))
    throw InputError({file, 1}, "not a PLY file (first line is not 'ply')");
  bool have_format = false;
  while (true) {
    if (!read_line(f, line, bytes)) throw fail("header ends before 'end_header'");
    ++h.header_lines;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto tok = split_ws(line);
    if (tok.empty()) continue;
    if (tok[0] == "end_header") break;
    if (tok[0] == "comment" || tok[0] == "obj_info") {
      const auto pos = line.find(tok[0]) + tok[0].size();
      std::string c = line.substr(std::min(line.size(), pos + 1));
      if (tok[0] == "comment") h.comments.push_back(c);
      continue;
    }
    if (tok[0] == "format") {
      if (tok.size() < 2) throw fail("format line without a format");
      if (tok[1] == "ascii") h.format = PlyFormat::Ascii;
      else if (tok[1] == "binary_little_endian") h.format = PlyFormat::BinaryLittleEndian;
      else if (tok[1] == "binary_big_endian") h.format = PlyFormat::BinaryBigEndian;
      else throw fail(fmt::format("unknown PLY format '{}'", tok[1]));
      if (tok.size() != 3 || tok[2] != "1.0") throw fail(fmt::format("PLY version '{}' (only 1.0 is defined)", tok.size() > 2 ? tok[2] : ""));
      have_format = true;
      continue;
    }
    if (tok[0] == "element") {
      if (tok.size() != 3) throw fail("element line must be 'element <name> <count>'");
      PlyElement e;
      e.name = std::string(tok[1]);
      auto [p, ec] = std::from_chars(tok[2].data(), tok[2].data() + tok[2].size(), e.count);
      if (ec != std::errc() || p != tok[2].data() + tok[2].size())
        throw fail(fmt::format("element count '{}' is not a non-negative integer", tok[2]));
      h.elements.push_back(std::move(e));
      continue;
    }
    if (tok[0] == "property") {
      if (h.elements.empty()) throw fail("property before any element");
      PlyProperty prop;
      if (tok.size() == 5 && tok[1] == "list") {
        auto ct = parse_type(tok[2]);
        auto vt = parse_type(tok[3]);
        if (!ct || !vt) throw fail(fmt::format("unknown list type in '{}'", line));
        prop.is_list = true;
        prop.list_count_type = *ct;
        prop.type = *vt;
        prop.name = std::string(tok[4]);
      } else if (tok.size() == 3) {
        auto t = parse_type(tok[1]);
        if (!t) throw fail(fmt::format("unknown property type '{}'", tok[1]));
        prop.type = *t;
        prop.name = std::string(tok[2]);
      } else {
        throw fail(fmt::format("malformed property line '{}'", line));
      }
      h.elements.back().properties.push_back(std::move(prop));
      continue;
    }
    throw fail(fmt::format("unknown header keyword '{}'", tok[0]));
  }
  if (!have_format) throw InputError({file}, "PLY header has no format line");
  h.header_bytes = bytes;
  return h;
}

// --- binary value decoding --------------------------------------------------------------------

template <class T>
T load(const unsigned char* p, bool swap) {
  T v;
  if (!swap) {
    std::memcpy(&v, p, sizeof(T));
    return v;
  }
  unsigned char b[sizeof(T)];
  for (std::size_t i = 0; i < sizeof(T); ++i) b[i] = p[sizeof(T) - 1 - i];
  std::memcpy(&v, b, sizeof(T));
  return v;
}

template <class T>
void store(unsigned char* p, T v, bool swap) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if (swap)
    for (std::size_t i = 0; i < sizeof(T); ++i) p[i] = b[sizeof(T) - 1 - i];
  else
    std::memcpy(p, b, sizeof(T));
}

// A stored value as the target type; a float beyond the target's range (a colour of 1e10, a normal
// of 1e300 read into float) saturates, NaN becomes 0 for integers: the conversion is undefined
// otherwise (found by the ply fuzz target).
template <class Dst, class Src>
Dst saturate(Src v) {
  if constexpr (std::is_floating_point_v<Src> && std::is_integral_v<Dst>) {
    if (!(v == v)) return 0;
    const double lo = static_cast<double>(std::numeric_limits<Dst>::min()), hi = static_cast<double>(std::numeric_limits<Dst>::max());
    return static_cast<Dst>(std::clamp(static_cast<double>(v), lo, hi));
  } else if constexpr (std::is_floating_point_v<Src> && std::is_floating_point_v<Dst> && sizeof(Dst) < sizeof(Src)) {
    const double m = std::numeric_limits<Dst>::max();
    return v > m ? std::numeric_limits<Dst>::infinity() : v < -m ? -std::numeric_limits<Dst>::infinity() : static_cast<Dst>(v);
  } else {
    return static_cast<Dst>(v);
  }
}

template <class Src, class Dst>
void decode_column(const unsigned char* src, std::size_t stride, std::size_t n, Dst* dst, std::size_t dst_stride,
                   bool swap) {
  for (std::size_t i = 0; i < n; ++i) dst[i * dst_stride] = saturate<Dst>(load<Src>(src + i * stride, swap));
}

template <class Dst>
void decode(ValueType t, const unsigned char* src, std::size_t stride, std::size_t n, Dst* dst, std::size_t ds,
            bool swap) {
  switch (t) {
    case ValueType::Int8: return decode_column<std::int8_t>(src, stride, n, dst, ds, swap);
    case ValueType::UInt8: return decode_column<std::uint8_t>(src, stride, n, dst, ds, swap);
    case ValueType::Int16: return decode_column<std::int16_t>(src, stride, n, dst, ds, swap);
    case ValueType::UInt16: return decode_column<std::uint16_t>(src, stride, n, dst, ds, swap);
    case ValueType::Int32: return decode_column<std::int32_t>(src, stride, n, dst, ds, swap);
    case ValueType::UInt32: return decode_column<std::uint32_t>(src, stride, n, dst, ds, swap);
    case ValueType::Float32: return decode_column<float>(src, stride, n, dst, ds, swap);
    case ValueType::Float64: return decode_column<double>(src, stride, n, dst, ds, swap);
  }
}

// Converts a double to a PLY storage type, rounding for integer types (NaN becomes 0).
template <class T>
T to_storage(double v) {
  if constexpr (std::is_floating_point_v<T>) {
    return static_cast<T>(v);
  } else {
    if (!std::isfinite(v)) return 0;
    const double lo = static_cast<double>(std::numeric_limits<T>::min());
    const double hi = static_cast<double>(std::numeric_limits<T>::max());
    return static_cast<T>(std::clamp(std::round(v), lo, hi));
  }
}

template <class Dst, class Src>
void encode_column(const Src* src, std::size_t src_stride, std::size_t n, unsigned char* dst, std::size_t stride,
                   bool swap) {
  for (std::size_t i = 0; i < n; ++i) {
    if constexpr (std::is_same_v<Src, double>)
      store<Dst>(dst + i * stride, to_storage<Dst>(src[i * src_stride]), swap);
    else
      store<Dst>(dst + i * stride, static_cast<Dst>(src[i * src_stride]), swap);
  }
}

template <class Src>
void encode(ValueType t, const Src* src, std::size_t ss, std::size_t n, unsigned char* dst, std::size_t stride,
            bool swap) {
  switch (t) {
    case ValueType::Int8: return encode_column<std::int8_t>(src, ss, n, dst, stride, swap);
    case ValueType::UInt8: return encode_column<std::uint8_t>(src, ss, n, dst, stride, swap);
    case ValueType::Int16: return encode_column<std::int16_t>(src, ss, n, dst, stride, swap);
    case ValueType::UInt16: return encode_column<std::uint16_t>(src, ss, n, dst, stride, swap);
    case ValueType::Int32: return encode_column<std::int32_t>(src, ss, n, dst, stride, swap);
    case ValueType::UInt32: return encode_column<std::uint32_t>(src, ss, n, dst, stride, swap);
    case ValueType::Float32: return encode_column<float>(src, ss, n, dst, stride, swap);
    case ValueType::Float64: return encode_column<double>(src, ss, n, dst, stride, swap);
  }
}

constexpr bool host_is_little_endian() { return std::endian::native == std::endian::little; }

// --- mapping of vertex properties to cloud attributes ------------------------------------------

enum class Target { Position, Normal, Color, Field };
struct Slot {
  Target target = Target::Field;
  int axis = 0;           // 0..2 for positions, normals, colours
  std::size_t field = 0;  // index into cloud.fields
  ValueType type = ValueType::Float32;
  std::size_t offset = 0;  // byte offset within a binary record
};

int axis_of(std::string_view name, std::array<std::string_view, 3> names) {
  for (int i = 0; i < 3; ++i)
    if (name == names[static_cast<std::size_t>(i)]) return i;
  return -1;
}

// Sizes an attribute array for n points, asking the kernel for transparent huge pages first: the
// first touch of fresh memory costs one page fault per 4 KiB page otherwise, which dominates reading
// a large cloud on virtual machines (measured here: ~20 us per fault, 2.3 s for 20M points).
template <class T>
void allocate(std::vector<T>& v, std::size_t n) {
  v.reserve(n);
#ifdef MADV_HUGEPAGE
  constexpr std::uintptr_t kHuge = 2u << 20;
  const auto begin = reinterpret_cast<std::uintptr_t>(v.data());
  const std::uintptr_t first = (begin + kHuge - 1) & ~(kHuge - 1);
  const std::uintptr_t last = (begin + n * sizeof(T)) & ~(kHuge - 1);
  if (last > first) ::madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
#endif
  v.resize(n);
}

// Decides where each vertex property goes; adds scalar fields to `cloud`.
std::vector<Slot> plan_slots(const PlyElement& vertex, PointCloud& cloud, const std::string& file) {
  std::vector<Slot> slots;
  std::array<int, 3> pos_seen{}, nrm_seen{}, col_seen{};
  for (const auto& p : vertex.properties) {
    if (p.is_list)
      throw InputError({file, 0, 0, fmt::format("vertex property '{}'", p.name)},
                       "list properties in the vertex element are not supported");
    Slot s;
    s.type = p.type;
    if (int a = axis_of(p.name, {"x", "y", "z"}); a >= 0) {
      s.target = Target::Position, s.axis = a, ++pos_seen[static_cast<std::size_t>(a)];
    } else if (int b = axis_of(p.name, {"nx", "ny", "nz"}); b >= 0) {
      s.target = Target::Normal, s.axis = b, ++nrm_seen[static_cast<std::size_t>(b)];
    } else if (int c = std::max({axis_of(p.name, {"red", "green", "blue"}), axis_of(p.name, {"r", "g", "b"}),
                                 axis_of(p.name, {"diffuse_red", "diffuse_green", "diffuse_blue"})});
               c >= 0 && p.type == ValueType::UInt8) {
      s.target = Target::Color, s.axis = c, ++col_seen[static_cast<std::size_t>(c)];
    } else {
      s.target = Target::Field;
      s.field = cloud.fields.size();
      cloud.fields.push_back({p.name, {}, p.type});
    }
    slots.push_back(s);
  }
  if (pos_seen != std::array<int, 3>{1, 1, 1})
    throw InputError({file}, "vertex element must have exactly one each of properties x, y and z");
  auto demote = [&](Target t, const std::array<int, 3>& seen) {
    if (seen == std::array<int, 3>{1, 1, 1}) return true;
    // An incomplete normal or colour triple is kept as plain scalar fields.
    for (std::size_t i = 0; i < slots.size(); ++i)
      if (slots[i].target == t) {
        slots[i].target = Target::Field;
        slots[i].field = cloud.fields.size();
        cloud.fields.push_back({vertex.properties[i].name, {}, slots[i].type});
      }
    return false;
  };
  const bool has_normals = demote(Target::Normal, nrm_seen);
  const bool has_colors = demote(Target::Color, col_seen);
  const std::size_t n = vertex.count;
  allocate(cloud.positions, n);
  if (has_normals) allocate(cloud.normals, n);
  if (has_colors) allocate(cloud.colors, n);
  for (auto& f : cloud.fields) allocate(f.values, n);
  return slots;
}

InputError bad_coordinate(const std::string& file, std::size_t line, std::size_t index) {
  return InputError({file, line, 0, fmt::format("vertex {}", index)},
                    "coordinate is NaN or infinite (pass --drop-invalid to skip such points)");
}

// Removes the points at sorted indices `bad` from every attribute.
void drop_points(PointCloud& cloud, const std::vector<std::size_t>& bad) {
  if (bad.empty()) return;
  auto compact = [&](auto& v) {
    if (v.empty()) return;
    std::size_t w = 0, b = 0;
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (b < bad.size() && bad[b] == i) {
        ++b;
        continue;
      }
      v[w++] = v[i];
    }
    v.resize(w);
  };
  compact(cloud.positions);
  compact(cloud.normals);
  compact(cloud.colors);
  for (auto& f : cloud.fields) compact(f.values);
}

bool is_index_list(const PlyProperty& p) { return p.is_list && (p.name == "vertex_indices" || p.name == "vertex_index"); }

InputError bad_index(const std::string& file, std::size_t line, const PlyElement& e, std::size_t record, double index,
                     std::size_t vertices) {
  return InputError({file, line, 0, fmt::format("element '{}' {}", e.name, record)},
                    fmt::format("vertex index {} outside the {} vertices the header declares", index, vertices));
}

// Moves past a binary element that is not the vertices, checking the vertex indices of a face
// list against `vertices` (a face past the cloud's end means the file is corrupt).
void pass_binary_element(std::FILE* f, const PlyElement& e, bool swap, const std::string& file, std::size_t vertices) {
  bool fixed = true;
  std::size_t size = 0;
  for (const auto& p : e.properties) {
    fixed = fixed && !p.is_list;
    size += value_size(p.type);
  }
  auto truncated = [&] { return InputError({file, 0, 0, fmt::format("element '{}'", e.name)}, "file is truncated"); };
  if (fixed) {
    if (fseeko(f, static_cast<off_t>(size * e.count), SEEK_CUR) != 0) throw truncated();
    return;
  }
  unsigned char buf[8];
  for (std::size_t i = 0; i < e.count; ++i)
    for (const auto& p : e.properties) {
      std::size_t n = 1;
      if (p.is_list) {
        if (std::fread(buf, value_size(p.list_count_type), 1, f) != 1) throw truncated();
        double count = 0;
        decode(p.list_count_type, buf, 0, 1, &count, 1, swap);
        if (!(count >= 0)) throw InputError({file, 0, 0, fmt::format("element '{}' {}", e.name, i)}, "negative list length");
        n = static_cast<std::size_t>(count);
      }
      if (!is_index_list(p)) {
        if (fseeko(f, static_cast<off_t>(n * value_size(p.type)), SEEK_CUR) != 0) throw truncated();
        continue;
      }
      for (std::size_t k = 0; k < n; ++k) {
        if (std::fread(buf, value_size(p.type), 1, f) != 1) throw truncated();
        double index = 0;
        decode(p.type, buf, 0, 1, &index, 1, swap);
        if (!(index >= 0 && index < static_cast<double>(vertices))) throw bad_index(file, 0, e, i, index, vertices);
      }
    }
}

void read_binary_vertices(std::FILE* f, const PlyHeader& h, const PlyElement& vertex, std::vector<Slot>& slots,
                          PointCloud& cloud, const CloudReadOptions& options, const std::string& file,
                          std::vector<std::size_t>& bad) {
  const bool swap = (h.format == PlyFormat::BinaryBigEndian) == host_is_little_endian();
  std::size_t record = 0;
  for (auto& s : slots) {
    s.offset = record;
    record += value_size(s.type);
  }
  const std::size_t n = vertex.count;
  // Fast path: records that are exactly x y z float64 in host order are read straight into place.
  bool direct = !swap && slots.size() == 3 && record == 24;
  for (int a = 0; a < 3 && direct; ++a) {
    const Slot& s = slots[static_cast<std::size_t>(a)];
    direct = s.target == Target::Position && s.axis == a && s.type == ValueType::Float64;
  }
  std::vector<unsigned char> buf(direct ? 0 : kChunkRecords * record);
  for (std::size_t start = 0; start < n; start += kChunkRecords) {
    const std::size_t m = std::min(kChunkRecords, n - start);
    unsigned char* data = direct ? reinterpret_cast<unsigned char*>(cloud.positions[start].data()) : buf.data();
    const std::size_t got = std::fread(data, record, m, f);
    if (got != m)
      throw InputError({file, 0, 0, fmt::format("vertex {}", start + got)},
                       fmt::format("file ends after {} of the {} vertices its header declares (truncated?)",
                                   start + got, n));
    if (!direct) {
      for (const auto& s : slots) {
        const unsigned char* src = data + s.offset;
        switch (s.target) {
          case Target::Position:
            decode(s.type, src, record, m, cloud.positions[start].data() + s.axis, 3, swap);
            break;
          case Target::Normal: decode(s.type, src, record, m, cloud.normals[start].data() + s.axis, 3, swap); break;
          case Target::Color:
            decode(s.type, src, record, m, &cloud.colors[start].r + s.axis, 3, swap);
            break;
          case Target::Field: decode(s.type, src, record, m, cloud.fields[s.field].values.data() + start, 1, swap); break;
        }
      }
    }
    for (std::size_t i = start; i < start + m; ++i) {
      if (!cloud.positions[i].allFinite()) {
        if (!options.drop_invalid) throw bad_coordinate(file, 0, i);
        bad.push_back(i);
      }
    }
  }
}

void read_ascii_vertices(std::FILE* f, const PlyHeader& h, const PlyElement& vertex, const std::vector<Slot>& slots,
                         PointCloud& cloud, const CloudReadOptions& options, const std::string& file,
                         std::vector<std::size_t>& bad) {
  char* line = nullptr;
  std::size_t cap = 0;
  std::unique_ptr<char, decltype(&std::free)> guard(nullptr, &std::free);
  std::size_t line_no = h.header_lines;
  auto next_line = [&]() -> std::string_view {
    const ssize_t len = ::getline(&line, &cap, f);
    guard.release();
    guard.reset(line);
    if (len < 0) return {};
    ++line_no;
    return std::string_view(line, static_cast<std::size_t>(len));
  };
  // Skip the elements that precede the vertex element (one line per record).
  for (const auto& e : h.elements) {
    if (&e == &vertex) break;
    for (std::size_t i = 0; i < e.count; ++i)
      if (next_line().empty() && std::feof(f))
        throw InputError({file, line_no}, fmt::format("file ends inside element '{}'", e.name));
  }
  const std::size_t n = vertex.count;
  for (std::size_t i = 0; i < n; ++i) {
    std::string_view s = next_line();
    if (s.empty() && std::feof(f))
      throw InputError({file, line_no + 1},
                       fmt::format("file ends after {} of the {} vertices its header declares (truncated?)", i, n));
    std::size_t pos = 0;
    for (std::size_t k = 0; k < slots.size(); ++k) {
      const std::string_view tok = next_token(s, pos);
      const std::size_t column = pos - tok.size() + 1;
      if (tok.empty())
        throw InputError({file, line_no, column}, fmt::format("expected {} values, found {}", slots.size(), k));
      bool too_large = false;  // "nan" and "inf" are numbers here, rejected below for coordinates
      const std::optional<double> parsed = parse_double(tok, &too_large);
      if (!parsed)
        throw InputError({file, line_no, column, fmt::format("property '{}'", vertex.properties[k].name)},
                         too_large ? fmt::format("'{}' is beyond the range of a double", tok) : fmt::format("'{}' is not a number", tok));
      double v = *parsed;
      const Slot& sl = slots[k];
      if (sl.type == ValueType::Float32) v = saturate<float>(v);  // the value the file stores
      switch (sl.target) {
        case Target::Position: cloud.positions[i][sl.axis] = v; break;
        case Target::Normal: cloud.normals[i][sl.axis] = saturate<float>(v); break;
        case Target::Color: (&cloud.colors[i].r)[sl.axis] = saturate<std::uint8_t>(v); break;
        case Target::Field: cloud.fields[sl.field].values[i] = v; break;
      }
    }
    if (!cloud.positions[i].allFinite()) {
      if (!options.drop_invalid) throw bad_coordinate(file, line_no, i);
      bad.push_back(i);
    }
  }
  // The elements after the vertices, one line per record: faces' vertex indices are checked.
  bool after = false;
  for (const auto& e : h.elements) {
    if (!after) {
      after = &e == &vertex;
      continue;
    }
    for (std::size_t r = 0; r < e.count; ++r) {
      std::string_view s = next_line();
      if (s.empty() && std::feof(f)) throw InputError({file, line_no + 1}, fmt::format("file ends inside element '{}'", e.name));
      std::size_t pos = 0;
      auto token = [&]() -> std::optional<double> {
        const std::string_view tok = next_token(s, pos);
        return tok.empty() ? std::nullopt : parse_double(tok);
      };
      const Location here{file, line_no, 0, fmt::format("element '{}' {}", e.name, r)};
      for (const auto& p : e.properties) {
        const std::optional<double> first = token();
        if (!first) throw InputError(here, fmt::format("expected a value for property '{}'", p.name));
        if (!p.is_list) continue;
        if (!(*first >= 0 && *first == std::floor(*first))) throw InputError(here, "bad list length");
        for (double k = 0; k < *first; ++k) {
          const std::optional<double> v = token();
          if (!v) throw InputError(here, fmt::format("list '{}' shorter than its length {}", p.name, *first));
          if (is_index_list(p) && !(*v >= 0 && *v < static_cast<double>(n))) throw bad_index(file, line_no, e, r, *v, n);
        }
      }
    }
  }
  for (std::string_view s = next_line(); !(s.empty() && std::feof(f)); s = next_line())
    if (s.find_first_not_of(" \t\r\n") != std::string_view::npos)
      throw InputError({file, line_no},
                       fmt::format("data beyond the elements the header declares ({} vertices): the header's counts are wrong", n));
}

}  // namespace

const char* to_string(PlyFormat f) {
  switch (f) {
    case PlyFormat::Ascii: return "ascii";
    case PlyFormat::BinaryLittleEndian: return "binary_little_endian";
    case PlyFormat::BinaryBigEndian: return "binary_big_endian";
  }
  return "?";
}

const PlyElement* PlyHeader::element(std::string_view name) const {
  for (const auto& e : elements)
    if (e.name == name) return &e;
  return nullptr;
}

PlyHeader read_ply_header(const fs::path& path) {
  File f = open_for_reading(path);
  return parse_header(f.get(), path.string());
}

PointCloud read_ply(const fs::path& path, const CloudReadOptions& options) {
  const std::string file = path.string();
  File f = open_for_reading(path);
  const PlyHeader h = parse_header(f.get(), file);
  const PlyElement* vertex = h.element("vertex");
  if (!vertex) throw InputError({file}, "PLY file has no 'vertex' element");

  PointCloud cloud;
  cloud.frame = options.default_frame;
  for (const auto& c : h.comments) {
    if (c.starts_with(kFrameComment))
      cloud.frame = Frame::parse(c.substr(std::strlen(kFrameComment)), {file, 0, 0, "comment pitlab_frame"});
  }

  const bool binary = h.format != PlyFormat::Ascii;
  struct stat st {};
  const bool have_size = ::fstat(fileno(f.get()), &st) == 0;
  const std::size_t data_bytes =
      have_size ? static_cast<std::size_t>(st.st_size) - std::min<std::size_t>(h.header_bytes, static_cast<std::size_t>(st.st_size)) : 0;
  if (!binary && have_size && vertex->count > data_bytes / 2) {
    // Every ASCII vertex line needs at least a digit and a newline: a larger count cannot be true,
    // and must not be allocated (the reader reports the exact line of a smaller shortfall).
    throw InputError({file, 0, 0, "element vertex"},
                     fmt::format("header declares {} vertices but the file has only {} bytes of data (truncated?)",
                                 vertex->count, data_bytes));
  }
  if (binary) {
    // Check the declared size against the file before allocating: a corrupt count must not
    // allocate gigabytes (only exact when no variable-size element precedes the vertices).
    std::size_t before = 0;
    bool exact = true;
    for (const auto& e : h.elements) {
      if (&e == vertex) break;
      for (const auto& p : e.properties) {
        exact = exact && !p.is_list;
        before += e.count * value_size(p.type);
      }
    }
    std::size_t record = 0;
    for (const auto& p : vertex->properties) record += value_size(p.type);
    if (exact && have_size && record > 0) {
      const std::size_t fit = (data_bytes - std::min(data_bytes, before)) / record;  // division: no overflow
      if (vertex->count > fit)
        throw InputError({file, 0, 0, fmt::format("vertex {}", fit)},
                         fmt::format("file ends after {} of the {} vertices its header declares (truncated?)", fit,
                                     vertex->count));
    }
  }

  std::vector<Slot> slots = plan_slots(*vertex, cloud, file);
  std::vector<std::size_t> bad;
  if (binary) {
    const bool swap = (h.format == PlyFormat::BinaryBigEndian) == host_is_little_endian();
    for (const auto& e : h.elements) {
      if (&e == vertex) break;
      pass_binary_element(f.get(), e, swap, file, vertex->count);
    }
    read_binary_vertices(f.get(), h, *vertex, slots, cloud, options, file, bad);
    bool after = false;
    for (const auto& e : h.elements) {
      if (after) pass_binary_element(f.get(), e, swap, file, vertex->count);
      after = after || &e == vertex;
    }
    // A header that declares fewer records than the file holds would lose the rest unseen (a line
    // end some writers leave after the data is tolerated: no record is that short).
    int extra = 0, c = 0;
    bool junk = false;
    while (extra < 3 && (c = std::fgetc(f.get())) != EOF) ++extra, junk = junk || (c != '\n' && c != '\r');
    if (junk || extra >= 3)
      throw InputError({file, 0, 0, "end of data"},
                       fmt::format("the file holds more data than the elements its header declares ({} vertices): the "
                                   "header's counts are wrong",
                                   vertex->count));
  } else {
    read_ascii_vertices(f.get(), h, *vertex, slots, cloud, options, file, bad);
  }
  if (!bad.empty()) {
    spdlog::warn("{}: dropped {} of {} points with NaN or infinite coordinates", file, bad.size(), cloud.size());
    drop_points(cloud, bad);
  }
  return cloud;
}

void write_ply(const fs::path& path, const PointCloud& cloud, const PlyWriteOptions& options) {
  cloud.check();
  const std::string file = path.string();
  const std::size_t n = cloud.size();
  const ValueType pos_type = options.positions_as_float ? ValueType::Float32 : ValueType::Float64;

  std::string header = "ply\n";
  header += fmt::format("format {} 1.0\n", to_string(options.format));
  header += fmt::format("comment {}{}\n", kFrameComment, cloud.frame.to_string());
  for (const auto& c : options.comments) header += fmt::format("comment {}\n", c);
  header += fmt::format("element vertex {}\n", n);
  for (const char* a : {"x", "y", "z"}) header += fmt::format("property {} {}\n", ply_type_name(pos_type), a);
  if (cloud.has_normals())
    for (const char* a : {"nx", "ny", "nz"}) header += fmt::format("property float {}\n", a);
  if (cloud.has_colors())
    for (const char* a : {"red", "green", "blue"}) header += fmt::format("property uchar {}\n", a);
  for (const auto& fl : cloud.fields) {
    if (fl.name.empty() || fl.name.find_first_of(" \t\n\r") != std::string::npos)
      throw Error(fmt::format("{}: scalar field name '{}' cannot be written to PLY", file, fl.name));
    header += fmt::format("property {} {}\n", ply_type_name(fl.storage), fl.name);
  }
  header += "end_header\n";

  AtomicOutput out(path);
  File f(std::fopen(out.temp_path().c_str(), "wb"));
  if (!f) throw Error(fmt::format("{}: cannot open for writing: {}", file, std::strerror(errno)));
  bool ok = std::fwrite(header.data(), 1, header.size(), f.get()) == header.size();

  if (options.format == PlyFormat::Ascii) {
    fmt::memory_buffer buf;
    for (std::size_t i = 0; i < n && ok; ++i) {
      const auto& p = cloud.positions[i];
      if (options.positions_as_float)
        fmt::format_to(std::back_inserter(buf), "{} {} {}", static_cast<float>(p.x()), static_cast<float>(p.y()),
                       static_cast<float>(p.z()));
      else
        fmt::format_to(std::back_inserter(buf), "{} {} {}", p.x(), p.y(), p.z());
      if (cloud.has_normals()) {
        const auto& q = cloud.normals[i];
        fmt::format_to(std::back_inserter(buf), " {} {} {}", q.x(), q.y(), q.z());
      }
      if (cloud.has_colors()) {
        const auto& c = cloud.colors[i];
        fmt::format_to(std::back_inserter(buf), " {} {} {}", c.r, c.g, c.b);
      }
      for (const auto& fl : cloud.fields) {
        const double v = fl.values[i];
        switch (fl.storage) {
          case ValueType::Float32: fmt::format_to(std::back_inserter(buf), " {}", static_cast<float>(v)); break;
          case ValueType::Float64: fmt::format_to(std::back_inserter(buf), " {}", v); break;
          default:
            fmt::format_to(std::back_inserter(buf), " {}", static_cast<long long>(to_storage<std::int64_t>(v)));
        }
      }
      buf.push_back('\n');
      if (buf.size() > (1u << 22)) {
        ok = std::fwrite(buf.data(), 1, buf.size(), f.get()) == buf.size();
        buf.clear();
      }
    }
    if (ok) ok = std::fwrite(buf.data(), 1, buf.size(), f.get()) == buf.size();
  } else {
    const bool swap = (options.format == PlyFormat::BinaryBigEndian) == host_is_little_endian();
    std::size_t record = 3 * value_size(pos_type) + (cloud.has_normals() ? 12 : 0) + (cloud.has_colors() ? 3 : 0);
    for (const auto& fl : cloud.fields) record += value_size(fl.storage);
    const bool direct = !swap && record == 24 && pos_type == ValueType::Float64;
    std::vector<unsigned char> buf(direct ? 0 : kChunkRecords * record);
    for (std::size_t start = 0; start < n && ok; start += kChunkRecords) {
      const std::size_t m = std::min(kChunkRecords, n - start);
      if (direct) {
        ok = std::fwrite(cloud.positions[start].data(), record, m, f.get()) == m;
        continue;
      }
      std::size_t off = 0;
      for (int a = 0; a < 3; ++a, off += value_size(pos_type))
        encode(pos_type, cloud.positions[start].data() + a, 3, m, buf.data() + off, record, swap);
      if (cloud.has_normals())
        for (int a = 0; a < 3; ++a, off += 4)
          encode(ValueType::Float32, cloud.normals[start].data() + a, 3, m, buf.data() + off, record, swap);
      if (cloud.has_colors())
        for (int a = 0; a < 3; ++a, off += 1)
          encode(ValueType::UInt8, &cloud.colors[start].r + a, 3, m, buf.data() + off, record, swap);
      for (const auto& fl : cloud.fields) {
        encode(fl.storage, fl.values.data() + start, 1, m, buf.data() + off, record, swap);
        off += value_size(fl.storage);
      }
      ok = std::fwrite(buf.data(), record, m, f.get()) == m;
    }
  }
  if (std::fclose(f.release()) != 0 || !ok) throw Error(fmt::format("{}: write failed: {}", file, std::strerror(errno)));
  out.commit();
}

}  // namespace pitlab
