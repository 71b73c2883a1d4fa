#include "pitlab/core/point_cloud.hpp"

#include <cmath>
#include <fmt/format.h>

#include "pitlab/core/error.hpp"

namespace pitlab {

std::size_t value_size(ValueType t) {
  switch (t) {
    case ValueType::Int8:
    case ValueType::UInt8: return 1;
    case ValueType::Int16:
    case ValueType::UInt16: return 2;
    case ValueType::Int32:
    case ValueType::UInt32:
    case ValueType::Float32: return 4;
    case ValueType::Float64: return 8;
  }
  return 0;
}

const char* ply_type_name(ValueType t) {
  switch (t) {
    case ValueType::Int8: return "char";
    case ValueType::UInt8: return "uchar";
    case ValueType::Int16: return "short";
    case ValueType::UInt16: return "ushort";
    case ValueType::Int32: return "int";
    case ValueType::UInt32: return "uint";
    case ValueType::Float32: return "float";
    case ValueType::Float64: return "double";
  }
  return "?";
}

ScalarField* PointCloud::field(std::string_view name) {
  for (auto& f : fields)
    if (f.name == name) return &f;
  return nullptr;
}

const ScalarField* PointCloud::field(std::string_view name) const {
  for (const auto& f : fields)
    if (f.name == name) return &f;
  return nullptr;
}

ScalarField& PointCloud::add_field(std::string_view name, ValueType storage) {
  if (ScalarField* f = field(name)) return *f;
  fields.push_back({std::string(name), std::vector<double>(size(), std::nan("")), storage});
  return fields.back();
}

PointCloud PointCloud::select(std::span<const std::size_t> indices) const {
  PointCloud out;
  out.frame = frame;
  out.positions.reserve(indices.size());
  for (std::size_t i : indices) out.positions.push_back(positions.at(i));
  if (has_normals()) {
    out.normals.reserve(indices.size());
    for (std::size_t i : indices) out.normals.push_back(normals[i]);
  }
  if (has_colors()) {
    out.colors.reserve(indices.size());
    for (std::size_t i : indices) out.colors.push_back(colors[i]);
  }
  for (const auto& f : fields) {
    ScalarField g{f.name, {}, f.storage};
    g.values.reserve(indices.size());
    for (std::size_t i : indices) g.values.push_back(f.values[i]);
    out.fields.push_back(std::move(g));
  }
  return out;
}

void PointCloud::check() const {
  const auto n = size();
  if (!normals.empty() && normals.size() != n)
    throw Error(fmt::format("point cloud has {} points but {} normals", n, normals.size()));
  if (!colors.empty() && colors.size() != n)
    throw Error(fmt::format("point cloud has {} points but {} colours", n, colors.size()));
  for (const auto& f : fields)
    if (f.values.size() != n)
      throw Error(fmt::format("point cloud has {} points but field '{}' has {} values", n, f.name, f.values.size()));
}

Bounds3 PointCloud::bounds() const {
  Bounds3 b;
  for (const auto& p : positions) b.extend(p);
  return b;
}

}  // namespace pitlab
