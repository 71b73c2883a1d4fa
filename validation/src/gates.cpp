#include "pitlab/validation/gates.hpp"

#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "pitlab/core/config.hpp"
#include "pitlab/core/text.hpp"

namespace pitlab::validation {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string default_name(const Gate& g) {
  const std::string unit = g.per.empty() ? "" : " x " + g.per;
  if (g.min && g.max) return fmt::format("{} <= {} <= {}{}", *g.min, g.metric, *g.max, unit);
  if (g.max) return fmt::format("{} <= {}{}", g.metric, *g.max, unit);
  return fmt::format("{} >= {}{}", g.metric, *g.min, unit);
}

}  // namespace

std::vector<Gate> read_gates(const std::filesystem::path& path) {
  const ConfigNode root = ConfigNode::load(path);
  std::vector<Gate> gates;
  for (const ConfigNode& n : root.children("gates")) {
    Gate g;
    g.metric = n.require<std::string>("metric");
    if (n.has("min")) g.min = n.require<double>("min");
    if (n.has("max")) g.max = n.require<double>("max");
    g.per = n.get<std::string>("per", "");
    g.where = n.location();
    g.name = n.has("name") ? n.require<std::string>("name") : "";
    n.finish();  // unknown keys first: a misspelt 'max' should be named as such
    if (!g.min && !g.max) throw n.error("a gate needs min, max or both");
    if (g.min && g.max && *g.min > *g.max) throw n.error("min is above max");
    if (g.name.empty()) g.name = default_name(g);
    gates.push_back(g);
  }
  root.finish();
  if (gates.empty()) throw InputError({path.string()}, "no gates listed (expected 'gates:' with at least one entry)");
  return gates;
}

std::optional<double> metric_value(const nlohmann::json& report, const std::string& path) {
  const nlohmann::json* node = &report;
  std::size_t start = 0;
  while (start <= path.size()) {
    const std::size_t dot = path.find('.', start);
    const std::string key = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (node->is_object()) {
      const auto it = node->find(key);
      if (it == node->end()) return std::nullopt;
      node = &*it;
    } else if (node->is_array()) {
      std::size_t used = 0;
      std::size_t index = 0;
      try {
        index = std::stoul(key, &used);
      } catch (const std::exception&) {
        return std::nullopt;
      }
      if (used != key.size() || index >= node->size()) return std::nullopt;
      node = &(*node)[index];
    } else {
      return std::nullopt;
    }
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  if (node->is_object() && node->contains("value")) node = &(*node)["value"];
  if (!node->is_number()) return std::nullopt;
  return node->get<double>();
}

void check_record_schema(const nlohmann::json& j, const std::string& file) {
  constexpr int kNewestVersion = 1;
  const nlohmann::json* schema = j.is_object() && j.contains("schema") ? &j["schema"] : nullptr;
  if (!schema || !schema->is_string() || !schema->get<std::string>().starts_with("pitlab."))
    throw InputError({file}, fmt::format("not a pitlab record: its 'schema' is {} (expected pitlab.report, pitlab.volume, ...)",
                                         schema ? schema->dump() : "missing"));
  const nlohmann::json* version = j.contains("schema_version") ? &j["schema_version"] : nullptr;
  if (!version || !version->is_number_integer())
    throw InputError({file}, fmt::format("{} record without an integer 'schema_version' ({})", schema->get<std::string>(),
                                         version ? version->dump() : "missing"));
  const auto v = version->get<long long>();
  if (v > kNewestVersion)
    throw InputError({file}, fmt::format("{} schema version {} is newer than this pitlab reads ({}): use a newer pitlab",
                                         schema->get<std::string>(), v, kNewestVersion));
  if (v < 1) throw InputError({file}, fmt::format("{} schema version {} is not one pitlab ever wrote", schema->get<std::string>(), v));
}

std::vector<GateResult> check_gates(const nlohmann::json& report, const std::vector<Gate>& gates) {
  std::vector<GateResult> out;
  for (const Gate& g : gates) {
    const auto v = metric_value(report, g.metric);
    if (!v) throw InputError(g.where, fmt::format("metric '{}' is not a number in the report", g.metric));
    double scale = 1.0;
    if (!g.per.empty()) {
      const auto p = metric_value(report, g.per);
      if (!p) throw InputError(g.where, fmt::format("metric '{}' (per) is not a number in the report", g.per));
      scale = *p;
    }
    GateResult r{g, *v, g.min ? *g.min * scale : -kInf, g.max ? *g.max * scale : kInf, false};
    r.passed = std::isfinite(r.value) && r.value >= r.lower && r.value <= r.upper;
    out.push_back(r);
  }
  return out;
}

std::string junit_xml(const std::vector<GateResult>& results, const std::string& suite) {
  std::size_t failures = 0;
  for (const auto& r : results) failures += r.passed ? 0 : 1;
  std::string x = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  x += fmt::format("<testsuites tests=\"{0}\" failures=\"{1}\">\n<testsuite name=\"{2}\" tests=\"{0}\" failures=\"{1}\">\n", results.size(),
                   failures, xml_escape(suite));
  for (const auto& r : results) {
    x += fmt::format("  <testcase classname=\"pitlab.gates\" name=\"{}\">", xml_escape(r.gate.name));
    if (!r.passed)
      x += fmt::format("<failure message=\"{}\">{} = {} outside [{}, {}]</failure>", xml_escape(fmt::format("measured {}", r.value)),
                       xml_escape(r.gate.metric), r.value, r.lower, r.upper);
    x += "</testcase>\n";
  }
  x += "</testsuite>\n</testsuites>\n";
  return x;
}

std::string gate_table(const std::vector<GateResult>& results) {
  std::string t = fmt::format("{:6} {:>14} {:>24}  {}\n", "result", "measured", "bounds", "gate");
  for (const auto& r : results)
    t += fmt::format("{:6} {:>14.6g} {:>24}  {}\n", r.passed ? "pass" : "FAIL", r.value, fmt::format("[{:.6g}, {:.6g}]", r.lower, r.upper),
                     r.gate.name);
  return t;
}

}  // namespace pitlab::validation
