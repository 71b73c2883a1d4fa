// YAML configuration with a small schema layer: every value is read through a ConfigNode, which
// checks its type and range and remembers which keys were read, so that an unknown (misspelt) key,
// a wrong type or a missing required key is an error naming `file:line:column` and the dotted key
// path ("scene.pool.length_m"). All pitlab configs (scenes, flights, studies) are read this way.
//
// Typical use, in a stage's option parser:
//   PoolOptions o;
//   o.length_m = node.get("length_m", 25.0, Range::positive());
//   o.seed     = node.get<std::uint64_t>("seed", 1);
//   node.finish();   // unknown keys under this node are errors
#pragma once

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "pitlab/core/error.hpp"
#include "pitlab/core/frame.hpp"

namespace pitlab {

// Allowed interval of a numeric value; unset ends are open to infinity.
struct Range {
  std::optional<double> min, max;
  bool min_exclusive = false, max_exclusive = false;

  static Range any() { return {}; }
  static Range positive() { return {0.0, std::nullopt, true, false}; }
  static Range non_negative() { return {0.0, std::nullopt, false, false}; }
  static Range closed(double lo, double hi) { return {lo, hi, false, false}; }
  static Range half_open(double lo, double hi) { return {lo, hi, false, true}; }  // [lo, hi)
  // Empty when v is inside, else the broken rule ("must be > 0").
  std::string violation(double v) const;
};

// A YAML document as JSON, for echoing configs into reports and truth files: mappings and
// sequences keep their structure, scalars that parse completely as numbers become numbers,
// true/false become booleans, everything else stays a string.
nlohmann::json yaml_to_json(const YAML::Node& node);

// A JSON file (pitlab's own records, GeoJSON). Throws InputError naming the file: cannot open,
// or "malformed JSON" at the byte where parsing failed.
nlohmann::json read_json(const std::filesystem::path& path);

class ConfigNode {
 public:
  // Loads a YAML file whose top level is a mapping. Syntax errors name file:line:column.
  static ConfigNode load(const std::filesystem::path& file);
  // Same for text already in memory; `name` is used as the file name in messages.
  static ConfigNode parse(const std::string& text, const std::string& name);

  bool has(std::string_view key) const;
  // The mapping's keys in file order (empty when the node is not a mapping); reading them is not
  // reading their values (finish() still reports those no one read).
  std::vector<std::string> keys() const;
  // Value of an optional key (the default when absent), checked for type and range.
  template <class T>
  T get(std::string_view key, const T& default_value, const Range& range = {}) const {
    return has(key) ? require<T>(key, range) : default_value;
  }
  // Value of a required key.
  template <class T>
  T require(std::string_view key, const Range& range = {}) const;
  // Lists of scalars.
  template <class T>
  std::vector<T> list(std::string_view key, const Range& range = {}) const;
  // Lists of lists of scalars, e.g. polygon vertices [[x, y], ...]; each inner list must have
  // `width` entries (0 = any).
  template <class T>
  std::vector<std::vector<T>> table(std::string_view key, std::size_t width = 0, const Range& range = {}) const;
  // Nested mappings and lists of mappings; each child must itself be finished.
  std::optional<ConfigNode> child(std::string_view key) const;
  ConfigNode require_child(std::string_view key) const;
  std::vector<ConfigNode> children(std::string_view key) const;

  // Throws InputError for the first key of this mapping that was never read.
  void finish() const;

  // An InputError located at this node or at one of its keys, for checks across several values
  // ("berm_width_m too wide for bench 3").
  InputError error(const std::string& message) const;
  InputError error_at(std::string_view key, const std::string& message) const;

  Location location() const;
  Location location_of(std::string_view key) const;
  const std::string& path() const { return path_; }  // dotted key path; empty at the root
  const YAML::Node& yaml() const { return node_; }

 private:
  ConfigNode(YAML::Node node, std::shared_ptr<const std::string> file, std::string path);
  YAML::Node value(std::string_view key) const;  // marks the key as read; throws if absent
  std::string key_path(std::string_view key) const;

  YAML::Node node_;
  std::shared_ptr<const std::string> file_;
  std::string path_;
  std::shared_ptr<std::set<std::string, std::less<>>> read_;
};

// Scalar conversions supported by require/get/list: bool, int, std::int64_t, std::uint64_t, double,
// std::string, Frame (Frame::parse syntax).
template <class T>
T convert_scalar(const YAML::Node& node, const Location& where);

template <class T>
T ConfigNode::require(std::string_view key, const Range& range) const {
  const YAML::Node v = value(key);
  const Location where = location_of(key);
  T out = convert_scalar<T>(v, where);
  if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
    if (auto bad = range.violation(static_cast<double>(out)); !bad.empty())
      throw InputError(where, bad + " (got " + v.Scalar() + ")");
  }
  return out;
}

template <class T>
std::vector<T> ConfigNode::list(std::string_view key, const Range& range) const {
  const YAML::Node v = value(key);
  if (!v.IsSequence()) throw InputError(location_of(key), "expected a list");
  std::vector<T> out;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const YAML::Node item = v[i];
    Location where{*file_, static_cast<std::size_t>(item.Mark().line + 1), static_cast<std::size_t>(item.Mark().column + 1),
                   "key '" + key_path(key) + "[" + std::to_string(i) + "]'"};
    T x = convert_scalar<T>(item, where);
    if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
      if (auto bad = range.violation(static_cast<double>(x)); !bad.empty())
        throw InputError(where, bad + " (got " + item.Scalar() + ")");
    }
    out.push_back(std::move(x));
  }
  return out;
}

template <class T>
std::vector<std::vector<T>> ConfigNode::table(std::string_view key, std::size_t width, const Range& range) const {
  const YAML::Node v = value(key);
  if (!v.IsSequence()) throw InputError(location_of(key), "expected a list of lists");
  std::vector<std::vector<T>> out;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const YAML::Node row = v[i];
    Location where{*file_, static_cast<std::size_t>(row.Mark().line + 1), static_cast<std::size_t>(row.Mark().column + 1),
                   "key '" + key_path(key) + "[" + std::to_string(i) + "]'"};
    if (!row.IsSequence() || (width && row.size() != width))
      throw InputError(where, width ? "expected a list of " + std::to_string(width) + " values" : "expected a list");
    std::vector<T> r;
    for (std::size_t j = 0; j < row.size(); ++j) {
      T x = convert_scalar<T>(row[j], where);
      if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
        if (auto bad = range.violation(static_cast<double>(x)); !bad.empty())
          throw InputError(where, bad + " (got " + row[j].Scalar() + ")");
      }
      r.push_back(std::move(x));
    }
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace pitlab
