// Accuracy gates: thresholds on the numbers of a JSON report (report.json, or any pitlab record:
// volume.json, icp.json, georef.json), checked so that a CI job fails when a method regresses.
//
// Gates file (YAML; unknown keys are errors):
//   gates:
//     - {metric: volume.error_pct, max: 1.0}                 # |value| is not taken: signs matter
//     - {metric: check_accuracy.rmse_z_m, max: 1.0, per: gsd_m, name: "RMSE_V <= 1 GSD"}
//     - {metric: inlier_fraction, min: 0.6}
// `metric` is a dotted path into the report (array elements by index: targets.0.error_m.2); a
// value that is an object with a "value" member is read through it. `per` scales the bounds by
// another metric of the same report (bounds in GSD, say). A metric the report does not contain is
// an error naming the gates file's line, never a silent pass.
#pragma once

#include <nlohmann/json.hpp>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "pitlab/core/error.hpp"

namespace pitlab::validation {

struct Gate {
  std::string name;    // shown in tables and JUnit; default "metric <= max" etc.
  std::string metric;  // dotted path
  std::optional<double> min, max;
  std::string per;     // metric the bounds are multiples of; empty = absolute
  Location where;      // in the gates file
};

std::vector<Gate> read_gates(const std::filesystem::path& path);

struct GateResult {
  Gate gate;
  double value = 0.0;
  double lower = 0.0, upper = 0.0;  // the bounds as applied (scaled by `per`); +-infinity when absent
  bool passed = false;
};

// The number at a dotted path, or nullopt when the report has none there (or it is not a number).
std::optional<double> metric_value(const nlohmann::json& report, const std::string& path);

// A pitlab record the gates can read: `schema` "pitlab.<kind>" and an integer `schema_version`
// this pitlab writes (1 for every record so far). Throws InputError naming `file` otherwise (a
// foreign JSON file, or one of a newer pitlab: its numbers may mean something else).
void check_record_schema(const nlohmann::json& record, const std::string& file);

// Throws InputError (at the gate's line) for a metric or `per` missing from the report.
std::vector<GateResult> check_gates(const nlohmann::json& report, const std::vector<Gate>& gates);

// A fixed-width table: result, measured value, bounds as applied, gate name; one line per gate.
std::string gate_table(const std::vector<GateResult>& results);

// JUnit XML (one testsuite, one testcase per gate, <failure> for a failed one) for CI systems.
std::string junit_xml(const std::vector<GateResult>& results, const std::string& suite);

}  // namespace pitlab::validation
