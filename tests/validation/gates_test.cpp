// Accuracy gates against a report whose numbers are written here: pass and fail at the bounds,
// bounds scaled by another metric, dotted paths into objects and arrays, and a metric the report
// lacks as an error at the gates file's line (never a silent pass).
#include "../core/test_util.hpp"
#include "pitlab/validation/gates.hpp"

namespace pitlab::validation {
namespace {

using test::TempDir;

const nlohmann::json kReport = nlohmann::json::parse(R"({
  "volume": {"error_pct": 0.42, "net_m3": {"value": -640.5, "unit": "m3"}},
  "check_accuracy": {"rmse_z_m": 0.061},
  "gsd_m": 0.082,
  "targets": [{"error_m": [0.01, -0.02, 0.03]}],
  "label": "not a number"
})");

TEST(Gates, PassAndFailAtTheBounds) {
  TempDir dir;
  test::write_file(dir / "g.yaml", R"(gates:
  - {metric: volume.error_pct, max: 0.5}
  - {metric: volume.error_pct, max: 0.42}
  - {metric: volume.error_pct, max: 0.4}
  - {metric: volume.net_m3, min: -646.4, max: -633.6, name: "net within 1 % of 640"}
  - {metric: check_accuracy.rmse_z_m, max: 1.0, per: gsd_m}
  - {metric: check_accuracy.rmse_z_m, max: 0.5, per: gsd_m}
  - {metric: targets.0.error_m.2, min: 0.0}
)");
  const auto r = check_gates(kReport, read_gates(dir / "g.yaml"));
  ASSERT_EQ(r.size(), 7u);
  EXPECT_TRUE(r[0].passed);
  EXPECT_TRUE(r[1].passed);  // the bound itself passes
  EXPECT_FALSE(r[2].passed);
  EXPECT_TRUE(r[3].passed);
  EXPECT_EQ(r[3].gate.name, "net within 1 % of 640");
  EXPECT_DOUBLE_EQ(r[3].value, -640.5);  // read through {"value": ...}
  EXPECT_TRUE(r[4].passed);               // 0.061 <= 1.0 x 0.082
  EXPECT_DOUBLE_EQ(r[5].upper, 0.041);    // 0.5 x 0.082
  EXPECT_FALSE(r[5].passed);
  EXPECT_TRUE(r[6].passed);
  EXPECT_DOUBLE_EQ(r[6].value, 0.03);
  EXPECT_EQ(r[0].gate.name, "volume.error_pct <= 0.5");

  const std::string x = junit_xml(r, "study <pool>");
  EXPECT_THAT(x, ::testing::HasSubstr(R"(<testsuite name="study &lt;pool&gt;" tests="7" failures="2">)"));
  std::size_t cases = 0, failures = 0;
  for (std::size_t p = x.find("<testcase"); p != std::string::npos; p = x.find("<testcase", p + 1)) ++cases;
  for (std::size_t p = x.find("<failure"); p != std::string::npos; p = x.find("<failure", p + 1)) ++failures;
  EXPECT_EQ(cases, 7u);
  EXPECT_EQ(failures, 2u);
}

TEST(GatesBadInput, MissingMetricsAndBadGatesNameTheLine) {
  TempDir dir;
  test::write_file(dir / "g.yaml", "gates:\n  - {metric: volume.error_pct, max: 1}\n  - {metric: volume.eror_pct, max: 1}\n");
  PITLAB_EXPECT_INPUT_ERROR(check_gates(kReport, read_gates(dir / "g.yaml")), "g.yaml:3", "'volume.eror_pct'", "not a number in the report");
  test::write_file(dir / "g.yaml", "gates:\n  - {metric: label, max: 1}\n");
  PITLAB_EXPECT_INPUT_ERROR(check_gates(kReport, read_gates(dir / "g.yaml")), "'label'");
  test::write_file(dir / "g.yaml", "gates:\n  - {metric: gsd_m, max: 1, per: targets.7.error_m.0}\n");
  PITLAB_EXPECT_INPUT_ERROR(check_gates(kReport, read_gates(dir / "g.yaml")), "(per)");
  test::write_file(dir / "g.yaml", "gates:\n  - {metric: gsd_m}\n");
  PITLAB_EXPECT_INPUT_ERROR(read_gates(dir / "g.yaml"), "g.yaml:2", "min, max or both");
  test::write_file(dir / "g.yaml", "gates:\n  - {metric: gsd_m, min: 2, max: 1}\n");
  PITLAB_EXPECT_INPUT_ERROR(read_gates(dir / "g.yaml"), "min is above max");
  test::write_file(dir / "g.yaml", "gates:\n  - {metric: gsd_m, maximum: 1}\n");
  PITLAB_EXPECT_INPUT_ERROR(read_gates(dir / "g.yaml"), "maximum");
  test::write_file(dir / "g.yaml", "gates: []\n");
  PITLAB_EXPECT_INPUT_ERROR(read_gates(dir / "g.yaml"), "no gates");
}

// Gates read pitlab's own records only, of a version this pitlab writes (issue 28: a report with
// schema_version 99 or a foreign schema passed).
TEST(GatesBadInput, RecordsOfAForeignSchemaOrANewerVersionAreRefused) {
  EXPECT_NO_THROW(check_record_schema({{"schema", "pitlab.volume"}, {"schema_version", 1}}, "v.json"));
  PITLAB_EXPECT_INPUT_ERROR(check_record_schema({{"schema", "pitlab.report"}, {"schema_version", 99}}, "r.json"), "r.json",
                            "pitlab.report schema version 99 is newer than this pitlab reads (1)");
  PITLAB_EXPECT_INPUT_ERROR(check_record_schema({{"schema", "other.tool"}, {"schema_version", 1}}, "o.json"), "o.json",
                            "not a pitlab record", "\"other.tool\"");
  PITLAB_EXPECT_INPUT_ERROR(check_record_schema({{"net_m3", 1.0}}, "n.json"), "n.json", "'schema' is missing");
  PITLAB_EXPECT_INPUT_ERROR(check_record_schema({{"schema", "pitlab.icp"}, {"schema_version", "1"}}, "i.json"),
                            "without an integer 'schema_version'");
  PITLAB_EXPECT_INPUT_ERROR(check_record_schema({{"schema", "pitlab.icp"}, {"schema_version", 0}}, "i.json"), "version 0");
  PITLAB_EXPECT_INPUT_ERROR(check_record_schema(nlohmann::json::array(), "a.json"), "not a pitlab record");
}

}  // namespace
}  // namespace pitlab::validation
