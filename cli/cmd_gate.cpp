// pitlab gate REPORT.json GATES.yaml [--junit gates.xml]: checks a report's numbers against
// thresholds (validation/gates.hpp), prints a pass/fail table with the measured values, writes
// JUnit XML for CI systems, and exits 1 when a gate fails.
#include <fmt/format.h>

#include <algorithm>
#include <memory>

#include "command.hpp"
#include "pitlab/core/atomic_file.hpp"
#include "pitlab/core/config.hpp"
#include "pitlab/core/error.hpp"
#include "pitlab/validation/gates.hpp"

namespace pitlab::cli {

Runner add_gate(CLI::App& app) {
  auto* sub = app.add_subcommand("gate", "check a JSON report against accuracy gates; exit 1 if one fails");
  auto report = std::make_shared<std::string>(), gates = std::make_shared<std::string>(), junit = std::make_shared<std::string>();
  sub->add_option("REPORT", *report, "JSON report (report.json, volume.json, icp.json, georef.json)")->required();
  sub->add_option("GATES", *gates, "gates YAML")->required();
  sub->add_option("--junit", *junit, "write JUnit XML here");
  return [=]() {
    const auto list = validation::read_gates(*gates);
    const nlohmann::json record = read_json(*report);
    validation::check_record_schema(record, *report);
    const auto results = validation::check_gates(record, list);
    fmt::print("{}", validation::gate_table(results));
    const auto failed = std::count_if(results.begin(), results.end(), [](const auto& r) { return !r.passed; });
    if (!junit->empty()) write_text_atomically(*junit, validation::junit_xml(results, "pitlab gates: " + *gates));
    if (failed) throw Error(fmt::format("{} of {} gates failed ({})", failed, results.size(), *gates));
    fmt::print("all {} gates passed\n", results.size());
    return 0;
  };
}

}  // namespace pitlab::cli
