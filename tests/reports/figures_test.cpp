// The report's building blocks: base64 (RFC 4648's test vectors), HTML escaping, gnuplot charts
// (a real gnuplot run), colour-mapped maps and the comparison table.
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "../core/test_util.hpp"
#include "figures.hpp"
#include "pitlab/core/process.hpp"
#include "pitlab/core/quote.hpp"
#include "pitlab/reports/html.hpp"
#include "pitlab/reports/sweep.hpp"

namespace pitlab::reports {
namespace {
using ::testing::HasSubstr;

TEST(Figures, Base64OfTheRfc4648Vectors) {
  EXPECT_EQ(base64(""), "");
  EXPECT_EQ(base64("f"), "Zg==");
  EXPECT_EQ(base64("fo"), "Zm8=");
  EXPECT_EQ(base64("foo"), "Zm9v");
  EXPECT_EQ(base64("foob"), "Zm9vYg==");
  EXPECT_EQ(base64("fooba"), "Zm9vYmE=");
  EXPECT_EQ(base64("foobar"), "Zm9vYmFy");
  EXPECT_EQ(base64(std::string("\xff\x00\x10", 3)), "/wAQ");
  EXPECT_EQ(xml_escape("a<b & \"c\">"), "a&lt;b &amp; &quot;c&quot;&gt;");
}

TEST(Figures, GnuplotChartIsAnSvgImageAndErrorsNameTheChart) {
  const std::string img = gnuplot_chart("plot 'd.dat' with lines notitle", {{"d.dat", "0 0\n1 1\n2 4\n"}}, 400, 300, "a test chart");
  EXPECT_THAT(img, HasSubstr("<img class=\"chart\" alt=\"a test chart\" src=\"data:image/svg+xml;base64,"));
  try {
    (void)gnuplot_chart("plot 'missing.dat' with lines", {}, 400, 300, "broken chart");
    ADD_FAILURE() << "expected an error";
  } catch (const Error& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("broken chart"));
    EXPECT_THAT(std::string(e.what()), HasSubstr("No data in plot"));  // gnuplot's own message
  }
}

// gnuplot itself is the truth: `print` of the literal shows the string (control characters as
// spaces), and none of the substitutions gnuplot knows (backquotes, macros) runs.
TEST(Figures, GnuplotStringLiteralsPrintBackAsWritten) {
  test::TempDir dir;
  const std::string marker = (dir / "PWNED").string();
  for (const std::string& s : {std::string("plain"), std::string("it's ''quoted''"), "`touch " + marker + "`", "@macro $(touch " + marker + ")",
                              "b' 1)\nsystem \"touch " + marker + "\"\nset xtics ('c", std::string("ends \\")}) {
    test::write_file(dir / "p.gp", "print " + gnuplot_string(s) + "\n");
    ProcessOptions o;
    o.cwd = dir.path();
    o.capture = true;
    const ProcessResult r = run_process({"gnuplot", "p.gp"}, o);
    std::string shown = s;
    for (char& c : shown) c = c == '\n' ? ' ' : c;
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_EQ(r.output, shown + "\n");
  }
  EXPECT_FALSE(std::filesystem::exists(marker));
}

// Issue 28: an axis value of a sweep file reached the report's gnuplot scripts unescaped, and
// gnuplot's `system` ran a shell. Every string a sweep file controls (axis keys and values, metric
// and budget source names) is hostile here; the report must be drawn and no command run.
TEST(SweepReport, HostileAxisValuesAndNamesStayText) {
  test::TempDir dir;
  const std::string marker = (dir / "PWNED").string();
  const std::string a = "b' 1)\nsystem \"touch " + marker + "\"\nset xtics ('c", b = "`touch " + marker + "`'$(touch " + marker + ")";
  const std::string key = "flight.x')\nsystem 'touch " + marker + "'\n#", metric = "m' `touch " + marker + "`", source = "s\" 1\nsystem \"touch " + marker;
  nlohmann::json runs = nlohmann::json::array(), configurations = nlohmann::json::array();
  int id = 0;
  for (const std::string& v : {a, b})
    for (double m : {1.0, 2.0}) runs.push_back({{"id", fmt::format("r{}", id++)}, {"budget", ""}, {"status", "ok"}, {"values", {{key, v}}}, {"metrics", {{metric, m}}}});
  for (const std::string& v : {a, b})
    configurations.push_back({{"configuration", configurations.size()}, {"values", {{key, v}}}, {"ok", 2}, {"runs", 2},
                              {"metrics", {{metric, {{"n", 2}, {"mean", 1.5}, {"sd", 0.7}}}}}});
  const nlohmann::json sweep = {
      {"name", "hostile"}, {"counts", {{"runs", 4}, {"ok", 4}, {"failed", 0}, {"not_run", 0}}}, {"design", "grid"}, {"repetitions", 2},
      {"seeds", "common"}, {"seed", 1}, {"axes", {{{"key", key}, {"values", {a, b}}}}}, {"coverage", nlohmann::json::object()},
      {"budget", {{metric, {{"mode", "on"}, {"rms_none", 1.0}, {"share_none", 0.5}, {"rms_all", 2.0},
                            {"sources", {{{"name", source}, {"rms_alone", 1.5}, {"mean_square_contribution", 1.25}, {"share", 0.3}}}}}}}},
      {"metrics", {metric}}, {"runs", runs}, {"configurations", configurations}, {"config", nlohmann::json::object()}};
  write_sweep_html(sweep, dir / "sweep.html");
  const std::string html = test::read_file(dir / "sweep.html");
  EXPECT_THAT(html, HasSubstr("alt=\"" + xml_escape(metric + " against " + key) + "\""));  // the chart was drawn
  EXPECT_THAT(html, HasSubstr("alt=\"" + xml_escape("error budget of " + metric) + "\""));
  EXPECT_FALSE(std::filesystem::exists(marker));
}

TEST(Figures, RasterMapScalesUpAndLabelsItsColourBar) {
  Raster r = Raster::filled(10, 5, {0.0, 5.0, 1.0, -1.0}, Frame{}, 0.0);
  r.at(3, 2) = std::nan("");
  r.at(4, 2) = 2.0;
  const std::string m = raster_map(r, Palette::Diverging, -2.0, 2.0, {{{1, 1}, {4, 1}, {4, 4}}}, 200, "m", "test map");
  EXPECT_THAT(m, HasSubstr("width=\"200\""));  // 10 cells scaled by 20
  EXPECT_THAT(m, HasSubstr("data:image/png;base64,"));
  EXPECT_THAT(m, HasSubstr("<span>-2.00 m</span><span>0.000 m</span><span>2.00 m</span>"));
  // RdBu's ends (ColorBrewer's darkest blue and red).
  EXPECT_THAT(m, HasSubstr("rgb(5,48,97) 0%"));
  EXPECT_THAT(m, HasSubstr("rgb(103,0,31) 100%"));
}

TEST(Compare, HeadlineTableAndSchemaChecks) {
  const nlohmann::json a = {{"schema", "pitlab.report"}, {"schema_version", 1}, {"volume", {{"error_pct", -0.5}}}, {"gsd_m", 0.04}};
  const nlohmann::json b = {{"schema", "pitlab.report"}, {"schema_version", 1}, {"volume", {{"error_pct", 1.25}}}, {"check", {{"rmse_v_m", 0.02}}}};
  const Comparison c = compare_reports({a, b}, {"helmert", "gcp-ba"});
  EXPECT_THAT(c.csv, HasSubstr("metric,unit,helmert,gcp-ba\n"));
  EXPECT_THAT(c.csv, HasSubstr("volume error (volume.error_pct),%,-0.5000,1.2500\n"));
  EXPECT_THAT(c.csv, HasSubstr("check points RMSE_V (check.rmse_v_m),m,-,0.0200\n"));
  EXPECT_EQ(c.csv.find("reprojection"), std::string::npos);  // in neither report: no row
  EXPECT_THAT(c.html, HasSubstr("<section id=\"comparison\">"));
  EXPECT_NO_THROW(check_report_schema(a, "a.json"));
  PITLAB_EXPECT_INPUT_ERROR(check_report_schema({{"schema", "pitlab.volume"}}, "v.json"), "v.json", "not a pitlab report");
  PITLAB_EXPECT_INPUT_ERROR(check_report_schema({{"schema", "pitlab.report"}, {"schema_version", 3}}, "n.json"), "version 3", "newer");
}

}  // namespace
}  // namespace pitlab::reports
