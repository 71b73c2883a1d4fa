// Building blocks of the HTML reports (internal to reports/): gnuplot charts, colour-mapped raster
// maps and the small text helpers the page needs.
#pragma once

#include <filesystem>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <string>
#include <utility>
#include <vector>

#include "pitlab/core/raster.hpp"
#include "pitlab/core/text.hpp"  // xml_escape

namespace pitlab::reports {

// Base64 (RFC 4648) of `bytes`, for data: URIs.
std::string base64(const std::string& bytes);

// Runs gnuplot on `script` (after `set terminal svg size W,H` and `set output`), with `data`
// written beside it as (file name, content) so the script refers to them by name; returns the
// chart as an <img> with an SVG data URI. Throws pitlab::Error naming gnuplot's first error line.
std::string gnuplot_chart(const std::string& script, const std::vector<std::pair<std::string, std::string>>& data, int width_px,
                          int height_px, const std::string& alt);

enum class Palette { Heights, Diverging };

// A raster as an <img> (PNG data URI) coloured over [lo, hi] (nodata light grey), scaled up to
// about `width_px`, with `outlines` (rings in the raster's frame) drawn in black, followed by a
// colour bar with its labels in `unit`.
std::string raster_map(const Raster& raster, Palette palette, double lo, double hi, const std::vector<std::vector<Eigen::Vector2d>>& outlines,
                       int width_px, const std::string& unit, const std::string& alt);

// A colour image on a raster grid (e.g. the orthomosaic, `transform` its cells) as an <img>,
// scaled to about `width_px`, with `marks` (positions in the grid's frame and their labels)
// circled in red at `mark_radius_m`.
struct Mark {
  Eigen::Vector2d xy;
  std::string label;
};
std::string image_map(const std::filesystem::path& image, const GeoTransform& transform, const std::vector<Mark>& marks, double mark_radius_m,
                      int width_px, const std::string& alt);

// The pages' shared style sheet, and their small helpers: the value at a dotted path (nullptr
// when absent), a number as text ("&ndash;" for none, scientific below 1e-3), a <section>.
extern const char* const kReportStyle;
const nlohmann::json* find(const nlohmann::json& j, const std::string& path);
std::string num(const nlohmann::json* v, int digits = 4);
std::string section(const std::string& id, const std::string& title, const std::string& body);

}  // namespace pitlab::reports
