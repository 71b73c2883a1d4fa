// The YAML schema layer: types, ranges, required keys and unknown keys, each located in the file.
#include "pitlab/core/config.hpp"
#include "test_util.hpp"

namespace pitlab {
namespace {

const char* kScene = R"(name: pool
seed: 42
frame: ENU(39.13,27.58,250)
pool:
  length_m: 25
  width_m: 12.5
  depths_m: [1.2, 2.0]
targets:
  - id: G1
    role: control
  - id: G2
    role: check
)";

TEST(Config, ReadsTypedValuesAndNestedNodes) {
  const ConfigNode root = ConfigNode::parse(kScene, "scene.yaml");
  EXPECT_EQ(root.require<std::string>("name"), "pool");
  EXPECT_EQ(root.require<std::uint64_t>("seed"), 42u);
  EXPECT_EQ(root.require<Frame>("frame"), Frame::enu({39.13, 27.58, 250}));
  EXPECT_EQ(root.get<double>("gsd_m", 0.05), 0.05);
  const ConfigNode pool = root.require_child("pool");
  EXPECT_EQ(pool.path(), "pool");
  EXPECT_DOUBLE_EQ(pool.require<double>("length_m", Range::positive()), 25.0);
  EXPECT_DOUBLE_EQ(pool.require<double>("width_m"), 12.5);
  EXPECT_EQ(pool.list<double>("depths_m", Range::positive()), (std::vector<double>{1.2, 2.0}));
  pool.finish();
  const auto targets = root.children("targets");
  ASSERT_EQ(targets.size(), 2u);
  EXPECT_EQ(targets[1].require<std::string>("role"), "check");
  EXPECT_EQ(targets[1].path(), "targets[1]");
  EXPECT_FALSE(root.child("absent").has_value());
  root.finish();
}

TEST(Config, UnknownKeyNamesFileLineColumnAndKnownKeys) {
  const ConfigNode root = ConfigNode::parse(kScene, "scene.yaml");
  const ConfigNode pool = root.require_child("pool");
  pool.require<double>("length_m");
  pool.require<double>("width_m");
  // depths_m never read: a misspelt or unsupported key must not be silently ignored.
  PITLAB_EXPECT_INPUT_ERROR(pool.finish(), "scene.yaml:7:3", "key 'pool.depths_m'", "unknown key",
                            "expected one of: length_m, width_m");
}

TEST(Config, WrongTypeAndRange) {
  const ConfigNode root = ConfigNode::parse("a: abc\nb: -3\nc: 2.5\nd: [1, x]\ne: {k: 1}\n", "t.yaml");
  PITLAB_EXPECT_INPUT_ERROR(root.require<double>("a"), "t.yaml:1:1", "key 'a'", "expected a number, found 'abc'");
  PITLAB_EXPECT_INPUT_ERROR(root.require<double>("b", Range::positive()), "t.yaml:2:1", "must be > 0 (got -3)");
  PITLAB_EXPECT_INPUT_ERROR(root.require<std::uint64_t>("b"), "t.yaml:2:1", "expected an integer >= 0");
  PITLAB_EXPECT_INPUT_ERROR(root.require<int>("c"), "t.yaml:3:1", "expected an integer");
  PITLAB_EXPECT_INPUT_ERROR(root.require<double>("c", Range::half_open(0.0, 0.95)), "must be < 0.95");
  PITLAB_EXPECT_INPUT_ERROR(root.list<double>("d"), "t.yaml:4:8", "key 'd[1]'", "expected a number");
  PITLAB_EXPECT_INPUT_ERROR(root.require<double>("e"), "t.yaml:5:1", "found a mapping");
  PITLAB_EXPECT_INPUT_ERROR(root.require_child("a"), "t.yaml:1:1", "expected a mapping");
}

TEST(Config, MissingRequiredKeyNamesTheParent) {
  const ConfigNode root = ConfigNode::parse("pool:\n  width_m: 3\n", "t.yaml");
  const ConfigNode pool = root.require_child("pool");
  PITLAB_EXPECT_INPUT_ERROR(pool.require<double>("length_m"), "t.yaml:2:3", "missing required key 'pool.length_m'");
}

// A key given twice in one mapping, at any depth or inside a list's mappings, is an error at the
// second one (yaml-cpp would let the first win silently); the same key in sibling mappings is fine.
TEST(Config, DuplicateKeysAreErrors) {
  PITLAB_EXPECT_INPUT_ERROR(ConfigNode::parse("name: a\nseed: 1\nname: b\n", "d.yaml"), "d.yaml:3:1", "key 'name'",
                            "duplicate key (first given on line 1)");
  PITLAB_EXPECT_INPUT_ERROR(ConfigNode::parse("pool:\n  length_m: 25\n  width_m: 5\n  length_m: 30\n", "d.yaml"),
                            "d.yaml:4:3", "key 'pool.length_m'", "first given on line 2");
  PITLAB_EXPECT_INPUT_ERROR(ConfigNode::parse("targets:\n  - {id: G1, id: G2}\n", "d.yaml"), "key 'targets[0].id'",
                            "duplicate key");
  EXPECT_NO_THROW(ConfigNode::parse("a: {k: 1}\nb: {k: 2}\nc: [{k: 1}, {k: 2}]\n", "ok.yaml"));
}

TEST(Config, SyntaxErrorAndFileErrors) {
  PITLAB_EXPECT_INPUT_ERROR(ConfigNode::parse("a: [1, 2\nb: 3\n", "bad.yaml"), "bad.yaml:", "YAML syntax error");
  PITLAB_EXPECT_INPUT_ERROR(ConfigNode::parse("- 1\n- 2\n", "list.yaml"), "list.yaml:1:1", "top level must be a mapping");
  PITLAB_EXPECT_INPUT_ERROR(ConfigNode::load("/nonexistent.yaml"), "/nonexistent.yaml", "no such file");
  PITLAB_EXPECT_INPUT_ERROR(ConfigNode::parse("f: UTM99N\n", "f.yaml").require<Frame>("f"), "f.yaml:1:1", "UTM zone 99");
  // Found by the cloud_csv fuzz target: a zone beyond int's range was converted to int (undefined;
  // frame names are read upper-cased).
  PITLAB_EXPECT_INPUT_ERROR(ConfigNode::parse("f: UTM1e300N\n", "f.yaml").require<Frame>("f"), "UTM zone 1E300 outside [1, 60]");
  PITLAB_EXPECT_INPUT_ERROR(ConfigNode::parse("f: EPSG:3262.5\n", "f.yaml").require<Frame>("f"), "UTM zone 2.5 is not a whole number");
}

TEST(Config, RangeRules) {
  EXPECT_EQ(Range::positive().violation(1e-9), "");
  EXPECT_NE(Range::positive().violation(0.0), "");
  EXPECT_EQ(Range::non_negative().violation(0.0), "");
  EXPECT_EQ(Range::half_open(0, 0.95).violation(0.0), "");
  EXPECT_NE(Range::half_open(0, 0.95).violation(0.95), "");
  EXPECT_NE(Range::any().violation(std::nan("")), "");
}

}  // namespace
}  // namespace pitlab

namespace pitlab {
namespace {
TEST(YamlToJson, KeepsStructureAndTypes) {
  const YAML::Node n = YAML::Load("a: 1.5\nb: [1, x, true]\nc: {d: -2e3, e: '07a'}\n");
  const nlohmann::json j = yaml_to_json(n);
  EXPECT_EQ(j["a"], 1.5);
  EXPECT_EQ(j["b"][0], 1.0);
  EXPECT_EQ(j["b"][1], "x");
  EXPECT_EQ(j["b"][2], true);
  EXPECT_EQ(j["c"]["d"], -2000.0);
  EXPECT_EQ(j["c"]["e"], "07a");
}
}  // namespace
}  // namespace pitlab
