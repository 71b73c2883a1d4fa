#include "pitlab/core/config.hpp"

#include <cmath>
#include <fmt/format.h>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace pitlab {
namespace {

Location mark_location(const std::string& file, const YAML::Mark& m, std::string detail) {
  if (m.is_null()) return {file, 0, 0, std::move(detail)};
  return {file, static_cast<std::size_t>(m.line + 1), static_cast<std::size_t>(m.column + 1), std::move(detail)};
}


// YAML 1.2 requires a mapping's keys to be unique, but yaml-cpp keeps both entries and a lookup
// returns the first: a second `length_m:` a user added further down would silently lose. Every
// mapping of the document is checked once, at load.
void check_unique_keys(const YAML::Node& n, const std::string& file, const std::string& path) {
  if (n.IsSequence()) {
    for (std::size_t i = 0; i < n.size(); ++i) check_unique_keys(n[i], file, path + "[" + std::to_string(i) + "]");
    return;
  }
  if (!n.IsMap()) return;
  std::vector<std::pair<std::string, YAML::Mark>> seen;
  for (auto it = n.begin(); it != n.end(); ++it) {
    const std::string key = it->first.IsScalar() ? it->first.Scalar() : std::string();
    const std::string child = path.empty() ? key : path + "." + key;
    for (const auto& [k, mark] : seen)
      if (k == key)
        throw InputError(mark_location(file, it->first.Mark(), "key '" + child + "'"),
                         fmt::format("duplicate key (first given on line {})", mark.line + 1));
    seen.emplace_back(key, it->first.Mark());
    check_unique_keys(it->second, file, child);
  }
}

template <class T>
T scalar_as(const YAML::Node& n, const Location& where, const char* expected) {
  if (!n.IsScalar()) throw InputError(where, fmt::format("expected {}, found a {}", expected, n.IsSequence() ? "list" : n.IsMap() ? "mapping" : "null value"));
  try {
    return n.as<T>();
  } catch (const YAML::Exception&) {
    throw InputError(where, fmt::format("expected {}, found '{}'", expected, n.Scalar()));
  }
}

}  // namespace

std::string Range::violation(double v) const {
  if (!std::isfinite(v)) return "must be a finite number";
  if (min && (min_exclusive ? !(v > *min) : !(v >= *min)))
    return fmt::format("must be {} {}", min_exclusive ? ">" : ">=", *min);
  if (max && (max_exclusive ? !(v < *max) : !(v <= *max)))
    return fmt::format("must be {} {}", max_exclusive ? "<" : "<=", *max);
  return {};
}

template <>
bool convert_scalar<bool>(const YAML::Node& n, const Location& w) { return scalar_as<bool>(n, w, "true or false"); }
template <>
int convert_scalar<int>(const YAML::Node& n, const Location& w) { return scalar_as<int>(n, w, "an integer"); }
template <>
std::int64_t convert_scalar<std::int64_t>(const YAML::Node& n, const Location& w) {
  return scalar_as<std::int64_t>(n, w, "an integer");
}
template <>
std::uint64_t convert_scalar<std::uint64_t>(const YAML::Node& n, const Location& w) {
  if (n.IsScalar() && n.Scalar().starts_with('-')) throw InputError(w, fmt::format("expected an integer >= 0, found '{}'", n.Scalar()));
  return scalar_as<std::uint64_t>(n, w, "an integer >= 0");
}
template <>
double convert_scalar<double>(const YAML::Node& n, const Location& w) { return scalar_as<double>(n, w, "a number"); }
template <>
std::string convert_scalar<std::string>(const YAML::Node& n, const Location& w) {
  return scalar_as<std::string>(n, w, "a string");
}
template <>
Frame convert_scalar<Frame>(const YAML::Node& n, const Location& w) {
  return Frame::parse(scalar_as<std::string>(n, w, "a frame name"), w);
}

ConfigNode::ConfigNode(YAML::Node node, std::shared_ptr<const std::string> file, std::string path)
    : node_(std::move(node)), file_(std::move(file)), path_(std::move(path)),
      read_(std::make_shared<std::set<std::string, std::less<>>>()) {}

ConfigNode ConfigNode::load(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) throw InputError({file.string()}, "no such file");
  std::ifstream in(file);
  if (!in) throw InputError({file.string()}, "cannot open");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse(ss.str(), file.string());
}

ConfigNode ConfigNode::parse(const std::string& text, const std::string& name) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw InputError(mark_location(name, e.mark, {}), fmt::format("YAML syntax error: {}", e.msg));
  }
  if (!root.IsMap()) throw InputError({name, 1, 1}, "top level must be a mapping of keys to values");
  check_unique_keys(root, name, "");
  return ConfigNode(root, std::make_shared<const std::string>(name), "");
}

bool ConfigNode::has(std::string_view key) const {
  if (!node_.IsMap()) return false;
  const YAML::Node v = node_[std::string(key)];
  return v.IsDefined() && !v.IsNull();
}

std::vector<std::string> ConfigNode::keys() const {
  std::vector<std::string> out;
  if (node_.IsMap())
    for (auto it = node_.begin(); it != node_.end(); ++it) out.push_back(it->first.IsScalar() ? it->first.Scalar() : std::string());
  return out;
}

std::string ConfigNode::key_path(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

YAML::Node ConfigNode::value(std::string_view key) const {
  read_->insert(std::string(key));
  if (!has(key)) throw InputError(location(), fmt::format("missing required key '{}'", key_path(key)));
  return node_[std::string(key)];
}

Location ConfigNode::location() const {
  return mark_location(*file_, node_.Mark(), path_.empty() ? std::string() : "key '" + path_ + "'");
}

Location ConfigNode::location_of(std::string_view key) const {
  if (node_.IsMap())
    for (auto it = node_.begin(); it != node_.end(); ++it)
      if (it->first.IsScalar() && it->first.Scalar() == key)
        return mark_location(*file_, it->first.Mark(), "key '" + key_path(key) + "'");
  return location();
}

std::optional<ConfigNode> ConfigNode::child(std::string_view key) const {
  read_->insert(std::string(key));
  if (!has(key)) return std::nullopt;
  return require_child(key);
}

ConfigNode ConfigNode::require_child(std::string_view key) const {
  const YAML::Node v = value(key);
  if (!v.IsMap()) throw InputError(location_of(key), "expected a mapping of keys to values");
  return ConfigNode(v, file_, key_path(key));
}

std::vector<ConfigNode> ConfigNode::children(std::string_view key) const {
  const YAML::Node v = value(key);
  if (!v.IsSequence()) throw InputError(location_of(key), "expected a list");
  std::vector<ConfigNode> out;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const std::string p = key_path(key) + "[" + std::to_string(i) + "]";
    if (!v[i].IsMap()) throw InputError(mark_location(*file_, v[i].Mark(), "key '" + p + "'"), "expected a mapping");
    out.push_back(ConfigNode(v[i], file_, p));
  }
  return out;
}

void ConfigNode::finish() const {
  if (!node_.IsMap()) return;
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    const std::string key = it->first.as<std::string>("");
    if (read_->count(key)) continue;
    std::string known;
    for (const auto& k : *read_) known += (known.empty() ? "" : ", ") + k;
    throw InputError(mark_location(*file_, it->first.Mark(), "key '" + key_path(key) + "'"),
                     known.empty() ? "unknown key" : fmt::format("unknown key (expected one of: {})", known));
  }
}

InputError ConfigNode::error(const std::string& message) const { return InputError(location(), message); }
InputError ConfigNode::error_at(std::string_view key, const std::string& message) const {
  return InputError(location_of(key), message);
}

nlohmann::json read_json(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError({path.string()}, "cannot open the file");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError({path.string(), 0, 0, fmt::format("byte {}", e.byte)}, "malformed JSON");
  } catch (const nlohmann::json::exception& e) {
    // A number beyond a double (out_of_range 406: fuzzed '...e529') and the like.
    throw InputError({path.string()}, fmt::format("malformed JSON: {}", e.what()));
  }
}

nlohmann::json yaml_to_json(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Map: {
      nlohmann::json o = nlohmann::json::object();
      for (const auto& kv : n) o[kv.first.as<std::string>()] = yaml_to_json(kv.second);
      return o;
    }
    case YAML::NodeType::Sequence: {
      nlohmann::json a = nlohmann::json::array();
      for (const auto& v : n) a.push_back(yaml_to_json(v));
      return a;
    }
    case YAML::NodeType::Scalar: {
      const std::string s = n.Scalar();
      char* end = nullptr;
      const double d = std::strtod(s.c_str(), &end);
      if (!s.empty() && end == s.c_str() + s.size()) return d;
      if (s == "true" || s == "false") return s == "true";
      return s;
    }
    default: return nullptr;
  }
}

}  // namespace pitlab
