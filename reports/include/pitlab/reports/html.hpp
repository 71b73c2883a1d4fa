// Reports for people: a self-contained report.html of a study (pitlab.report v1, docs/studies.md)
// and a side-by-side comparison of several reports. Charts are drawn by gnuplot (SVG, inlined),
// raster maps by OpenCV (colour-mapped PNG, inlined as base64); the page has no script and no
// external URL, so it opens offline and can be mailed as one file.
#pragma once

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace pitlab::reports {

// Rasters and outlines drawn as maps; an empty path leaves its map out.
struct HtmlAssets {
  std::filesystem::path dsm;        // estimated DSM (heights)
  std::filesystem::path ortho;      // orthomosaic on the DSM's grid (RGBA GeoTIFF), the true targets circled
  std::filesystem::path dsm_error;  // estimated - true DSM
  std::filesystem::path dod;        // the volume's DEM of difference (surface - reference)
  std::filesystem::path mask;       // volume mask polygon, outlined on the maps
  // M3C2 on the core points' grid: distance; distance where each test finds it significant;
  // change ratio; distance - true distance.
  std::filesystem::path m3c2_distance, m3c2_internal, m3c2_external, m3c2_ratio, m3c2_error;
};

// Writes `path` (atomically). Sections appear for the parts `report` holds: summary, flight plan,
// reconstruction, targets (residual vectors and table), DSM error (map and histogram), volume,
// stage timings, configuration and versions. Throws pitlab::Error when gnuplot fails.
void write_report_html(const nlohmann::json& report, const HtmlAssets& assets, const std::filesystem::path& path);

// The headline metrics of a report as (label, dotted metric path, unit) rows: what the summary
// and `pitlab compare` show.
struct Headline {
  const char* label;
  const char* metric;
  const char* unit;
};
const std::vector<Headline>& headlines();

// A comparison of reports (e.g. pitlab's reconstruction vs COLMAP's on one flight; Helmert vs
// GCP-BA): a table of every headline metric per report, as text for a terminal, CSV and HTML.
struct Comparison {
  std::string text, csv, html;
};
Comparison compare_reports(const std::vector<nlohmann::json>& reports, const std::vector<std::string>& labels);

// Refuses what is not a pitlab.report of a version this build reads (names `file`).
void check_report_schema(const nlohmann::json& report, const std::string& file);

}  // namespace pitlab::reports
