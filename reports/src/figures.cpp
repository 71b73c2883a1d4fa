#include "figures.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <sstream>

#include "pitlab/core/error.hpp"
#include "pitlab/core/process.hpp"
#include "pitlab/core/text.hpp"

namespace pitlab::reports {
namespace fs = std::filesystem;
using json = nlohmann::json;

std::string base64(const std::string& bytes) {
  static const char* const kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = static_cast<unsigned char>(bytes[i]) << 16 | static_cast<unsigned char>(bytes[i + 1]) << 8 | static_cast<unsigned char>(bytes[i + 2]);
    out += {kAlphabet[v >> 18 & 63], kAlphabet[v >> 12 & 63], kAlphabet[v >> 6 & 63], kAlphabet[v & 63]};
  }
  if (i + 1 == bytes.size()) {
    const unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    out += {kAlphabet[v >> 18 & 63], kAlphabet[v >> 12 & 63], '=', '='};
  } else if (i + 2 == bytes.size()) {
    const unsigned v = static_cast<unsigned char>(bytes[i]) << 16 | static_cast<unsigned char>(bytes[i + 1]) << 8;
    out += {kAlphabet[v >> 18 & 63], kAlphabet[v >> 12 & 63], kAlphabet[v >> 6 & 63], '='};
  }
  return out;
}

namespace {

// A scratch folder removed when the chart is done.
struct TempDir {
  fs::path path;
  TempDir() {
    std::string t = (fs::temp_directory_path() / "pitlab-chart-XXXXXX").string();
    if (!::mkdtemp(t.data())) throw Error("report: cannot create a temporary folder for gnuplot");
    path = t;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

// ColorBrewer RdBu (11 classes, reversed: blue = negative = surface too low), the usual
// diverging map for signed elevation differences.
cv::Mat diverging_lut() {
  static const int rgb[][3] = {{5, 48, 97},    {33, 102, 172}, {67, 147, 195}, {146, 197, 222}, {209, 229, 240}, {247, 247, 247},
                               {253, 219, 199}, {244, 165, 130}, {214, 96, 77},  {178, 24, 43},   {103, 0, 31}};
  cv::Mat lut(1, 256, CV_8UC3);
  for (int i = 0; i < 256; ++i) {
    const double t = i / 255.0 * 10.0;
    const int k = std::min(9, static_cast<int>(t));
    const double f = t - k;
    auto& px = lut.at<cv::Vec3b>(0, i);
    for (int c = 0; c < 3; ++c) px[2 - c] = static_cast<unsigned char>(std::lround((1 - f) * rgb[k][c] + f * rgb[k + 1][c]));  // BGR
  }
  return lut;
}

cv::Mat colour(const cv::Mat& gray, Palette palette) {
  cv::Mat out;
  if (palette == Palette::Heights)
    cv::applyColorMap(gray, out, cv::COLORMAP_VIRIDIS);
  else {
    cv::Mat bgr;
    cv::cvtColor(gray, bgr, cv::COLOR_GRAY2BGR);
    cv::LUT(bgr, diverging_lut(), out);
  }
  return out;
}

std::string label(double v) { return std::abs(v) >= 100 ? fmt::format("{:.0f}", v) : std::abs(v) >= 1 ? fmt::format("{:.2f}", v) : fmt::format("{:.3f}", v); }

}  // namespace

std::string gnuplot_chart(const std::string& script, const std::vector<std::pair<std::string, std::string>>& data, int width_px,
                          int height_px, const std::string& alt) {
  TempDir dir;
  for (const auto& [name, content] : data) std::ofstream(dir.path / name, std::ios::binary) << content;
  std::ofstream(dir.path / "chart.gp") << fmt::format(
      "set terminal svg size {},{} enhanced font 'DejaVu Sans,12' background rgb 'white'\nset output 'chart.svg'\n{}\nunset output\n",
      width_px, height_px, script);
  ProcessOptions run;
  run.cwd = dir.path;
  run.output = dir.path / "gnuplot.log";
  const int rc = run_process({"gnuplot", "chart.gp"}, run).exit_code;
  const std::string svg = fs::exists(dir.path / "chart.svg") ? read_file(dir.path / "chart.svg") : "";
  if (rc != 0 || svg.find("<svg") == std::string::npos) {
    std::string log = fs::exists(dir.path / "gnuplot.log") ? read_file(dir.path / "gnuplot.log") : "", first;
    std::istringstream lines(log);
    for (std::string l; std::getline(lines, l);)
      if (!l.empty() && l.find_first_not_of(" ^") != std::string::npos) first = l;
    throw Error(fmt::format("report: gnuplot failed for the chart '{}'{}", alt,
                            first.empty() ? " (is gnuplot installed? scripts/install-deps installs it)" : ": " + first));
  }
  return fmt::format("<img class=\"chart\" alt=\"{}\" src=\"data:image/svg+xml;base64,{}\">", xml_escape(alt), base64(svg.substr(svg.find("<svg"))));
}

std::string raster_map(const Raster& raster, Palette palette, double lo, double hi, const std::vector<std::vector<Eigen::Vector2d>>& outlines,
                       int width_px, const std::string& unit, const std::string& alt) {
  if (raster.width <= 0 || raster.height <= 0) return "<p>(empty raster)</p>";
  if (!(hi > lo)) hi = lo + 1e-6;
  cv::Mat gray(raster.height, raster.width, CV_8UC1);
  cv::Mat nodata(raster.height, raster.width, CV_8UC1, cv::Scalar(0));
  for (int r = 0; r < raster.height; ++r)
    for (int c = 0; c < raster.width; ++c) {
      const double v = raster.at(c, r);
      if (std::isnan(v)) {
        nodata.at<unsigned char>(r, c) = 255;
        gray.at<unsigned char>(r, c) = 0;
      } else {
        gray.at<unsigned char>(r, c) = static_cast<unsigned char>(std::lround(std::clamp((v - lo) / (hi - lo), 0.0, 1.0) * 255.0));
      }
    }
  cv::Mat img = colour(gray, palette);
  img.setTo(cv::Scalar(220, 220, 220), nodata);
  // Small rasters are scaled up by whole cells (crisp), large ones down to the width (averaged).
  double k = std::max(1.0, std::round(static_cast<double>(width_px) / raster.width));
  if (raster.width > width_px) k = static_cast<double>(width_px) / raster.width;
  if (k > 1) cv::resize(img, img, cv::Size(), k, k, cv::INTER_NEAREST);
  if (k < 1) cv::resize(img, img, cv::Size(), k, k, cv::INTER_AREA);
  for (const auto& ring : outlines) {
    std::vector<cv::Point> pts;
    for (const auto& p : ring) {
      const Eigen::Vector2d cr = raster.transform.col_row(p) * k;
      pts.emplace_back(static_cast<int>(std::lround(cr.x())), static_cast<int>(std::lround(cr.y())));
    }
    if (pts.size() > 1) cv::polylines(img, pts, true, cv::Scalar(0, 0, 0), 2, cv::LINE_AA);
  }
  std::vector<unsigned char> png;
  cv::imencode(".png", img, png);
  // The colour bar: the palette sampled at 11 stops as a CSS gradient, labelled at its ends and middle.
  cv::Mat ramp(1, 11, CV_8UC1);
  for (int i = 0; i < 11; ++i) ramp.at<unsigned char>(0, i) = static_cast<unsigned char>(std::lround(i * 25.5));
  const cv::Mat stops = colour(ramp, palette);
  std::string gradient;
  for (int i = 0; i < 11; ++i) {
    const auto& px = stops.at<cv::Vec3b>(0, i);
    gradient += fmt::format("{}rgb({},{},{}) {}%", i ? ", " : "", px[2], px[1], px[0], i * 10);
  }
  return fmt::format(
      "<figure class=\"map\" style=\"width: {}px\"><img alt=\"{}\" width=\"{}\" src=\"data:image/png;base64,{}\">"
      "<div class=\"colorbar\" style=\"background: linear-gradient(to right, {})\"></div>"
      "<div class=\"colorbar-labels\"><span>{} {}</span><span>{} {}</span><span>{} {}</span></div>"
      "<figcaption>{}; grey: no data</figcaption></figure>",
      img.cols, xml_escape(alt), img.cols, base64(std::string(png.begin(), png.end())), gradient, label(lo), unit, label(0.5 * (lo + hi)), unit, label(hi),
      unit, xml_escape(alt));
}

std::string image_map(const std::filesystem::path& path, const GeoTransform& t, const std::vector<Mark>& marks, double mark_radius_m, int width_px,
                      const std::string& alt) {
  cv::Mat img = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  if (img.empty()) return "<p>(" + xml_escape(path.filename().string()) + ": not readable)</p>";
  if (img.channels() == 4) {  // transparent cells light grey, as nodata on the other maps
    cv::Mat bgr;
    cv::cvtColor(img, bgr, cv::COLOR_BGRA2BGR);
    std::vector<cv::Mat> ch;
    cv::split(img, ch);
    bgr.setTo(cv::Scalar(220, 220, 220), ch[3] == 0);
    img = bgr;
  }
  const double k = static_cast<double>(width_px) / img.cols;
  cv::resize(img, img, cv::Size(), k, k, k < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
  const int radius = std::max(4, static_cast<int>(std::lround(mark_radius_m / std::abs(t.cell_width) * k)));
  for (const auto& m : marks) {
    const Eigen::Vector2d cr = t.col_row(m.xy) * k;
    const cv::Point c(static_cast<int>(std::lround(cr.x())), static_cast<int>(std::lround(cr.y())));
    cv::circle(img, c, radius, cv::Scalar(0, 0, 255), 2, cv::LINE_AA);
    cv::putText(img, m.label, c + cv::Point(radius + 2, -radius), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 255), 1, cv::LINE_AA);
  }
  std::vector<unsigned char> png;
  cv::imencode(".png", img, png);
  return fmt::format("<figure class=\"map\" style=\"width: {}px\"><img alt=\"{}\" width=\"{}\" src=\"data:image/png;base64,{}\">"
                     "<figcaption>{}</figcaption></figure>\n",
                     width_px, xml_escape(alt), width_px, base64(std::string(png.begin(), png.end())), xml_escape(alt));
}

const char* const kReportStyle = R"(
body { font-family: 'DejaVu Sans', sans-serif; margin: 2em auto; max-width: 1100px; color: #222; line-height: 1.4; }
h1 { margin-bottom: 0.2em; } h2 { border-bottom: 1px solid #ccc; padding-bottom: 0.2em; margin-top: 2em; }
table { border-collapse: collapse; margin: 0.8em 0; } th, td { border: 1px solid #ccc; padding: 0.25em 0.7em; text-align: right; }
th { background: #f0f0f0; } td.l, th.l { text-align: left; }
.headline td.v { font-weight: bold; font-size: 1.1em; }
.maps { display: flex; flex-wrap: wrap; gap: 1.5em; } figure.map { margin: 0; }
figure.map img { image-rendering: pixelated; border: 1px solid #999; display: block; }
.colorbar { height: 14px; border: 1px solid #999; margin-top: 4px; }
.colorbar-labels { display: flex; justify-content: space-between; font-size: 0.85em; }
figcaption { font-size: 0.9em; color: #555; } img.chart { max-width: 100%; }
pre { background: #f7f7f7; padding: 0.8em; overflow-x: auto; font-size: 0.85em; }
.note { color: #555; font-size: 0.92em; }
)";

const json* find(const json& j, const std::string& path) {
  const json* p = &j;
  std::size_t start = 0;
  while (start <= path.size()) {
    const std::size_t dot = path.find('.', start);
    const std::string key = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (!p->is_object() || !p->contains(key)) return nullptr;
    p = &(*p)[key];
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return p;
}

std::string num(const json* v, int digits) {
  if (!v || v->is_null()) return "&ndash;";
  if (v->is_number_integer() || v->is_number_unsigned()) return fmt::format("{}", v->get<long long>());
  if (!v->is_number()) return xml_escape(v->dump());
  const double x = v->get<double>();
  if (x != 0 && std::abs(x) < 1e-3) return fmt::format("{:.3e}", x);
  return fmt::format("{:.{}f}", x, std::abs(x) >= 1000 ? 1 : digits);
}

std::string section(const std::string& id, const std::string& title, const std::string& body) {
  return fmt::format("<section id=\"{}\">\n<h2>{}</h2>\n{}</section>\n", id, title, body);
}

}  // namespace pitlab::reports
