// The report's building blocks: base64 (RFC 4648's test vectors), HTML escaping, gnuplot charts
// (a real gnuplot run), colour-mapped maps and the comparison table.
#include <nlohmann/json.hpp>

#include "../core/test_util.hpp"
#include "figures.hpp"
#include "pitlab/reports/html.hpp"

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
