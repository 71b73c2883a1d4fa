// The HTML page of a parameter sweep (pitlab.sweep v1, docs/sweeps.md): runs and failures,
// every metric against every axis with its Monte Carlo spread (gnuplot SVG), the coverage of the
// stated 95 % intervals, the error budget and the table of configurations. Self-contained like
// report.html: no script, no external URL.
#pragma once

#include <nlohmann/json.hpp>

#include <filesystem>

namespace pitlab::reports {

// Writes `path` atomically. Throws pitlab::Error when gnuplot fails.
void write_sweep_html(const nlohmann::json& sweep, const std::filesystem::path& path);

}  // namespace pitlab::reports
