// PointCloud: the currency between reconstruction, estimators and validation.
//
// Positions are float64 in the cloud's `frame` (see frame.hpp for axis conventions). Keep coordinates
// near a local origin (ENU) for processing: float64 keeps 0.1 mm at 1e9 m, but many peers convert to
// float32, which keeps only ~6 cm at UTM northings of 4e6 m.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "pitlab/core/frame.hpp"

namespace pitlab {

// Storage type a scalar field prefers in files (PLY property type). Values are held as double in
// memory; the type is kept so that a read-write round trip preserves the file's layout.
enum class ValueType : std::uint8_t { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };
std::size_t value_size(ValueType t);
const char* ply_type_name(ValueType t);  // "char", "uchar", ..., "double"

struct ScalarField {
  std::string name;
  std::vector<double> values;
  ValueType storage = ValueType::Float64;
};

struct Rgb8 {
  std::uint8_t r = 0, g = 0, b = 0;
  bool operator==(const Rgb8&) const = default;
};

struct Bounds3 {
  Eigen::Vector3d min = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d max = Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity());
  bool empty() const { return !(min.x() <= max.x()); }
  void extend(const Eigen::Vector3d& p) {
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
  }
};

// A point cloud with optional per-point attributes. Each attribute vector is either empty or has
// exactly size() entries (check() enforces it).
struct PointCloud {
  Frame frame;
  std::vector<Eigen::Vector3d> positions;  // metres (degrees for x, y in the Wgs84 frame)
  std::vector<Eigen::Vector3f> normals;    // unit vectors in the same frame; empty if absent
  std::vector<Rgb8> colors;                // empty if absent
  std::vector<ScalarField> fields;         // named per-point values, e.g. "intensity", "sigma_m"

  std::size_t size() const { return positions.size(); }
  bool empty() const { return positions.empty(); }
  bool has_normals() const { return !normals.empty(); }
  bool has_colors() const { return !colors.empty(); }

  ScalarField* field(std::string_view name);
  const ScalarField* field(std::string_view name) const;
  // Adds a field filled with NaN (or returns the existing one of that name).
  ScalarField& add_field(std::string_view name, ValueType storage = ValueType::Float64);

  // Copies the points at `indices` (with all attributes) into a new cloud: the cost is that of the
  // selection, not of the whole cloud, so subsampling 1 % of 20M points copies 200k points.
  PointCloud select(std::span<const std::size_t> indices) const;
  // Throws pitlab::Error if an attribute's length differs from the number of points.
  void check() const;
  Bounds3 bounds() const;
};

// Options shared by every cloud reader (PLY, CSV, XYZ).
struct CloudReadOptions {
  // Points with a NaN or infinite coordinate are an error (naming the vertex or line) unless this is
  // set, in which case they are dropped and counted in a warning.
  bool drop_invalid = false;
  // Frame to use when the file records none.
  Frame default_frame;
};

}  // namespace pitlab
