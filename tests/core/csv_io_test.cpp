// CSV/XYZ clouds, GCP lists and polygon masks: round trips and bad input.
#include <cmath>

#include "pitlab/core/cloud_io.hpp"
#include "pitlab/core/gcp_io.hpp"
#include "pitlab/core/polygon_io.hpp"
#include "pitlab/core/text.hpp"
#include "test_util.hpp"

namespace pitlab {
namespace {
using test::TempDir;

TEST(CsvCloud, RoundTripWithAttributes) {
  TempDir dir;
  PointCloud c;
  c.frame = Frame::utm(35, true);
  c.positions = {{500000.125, 4330000.5, 210.25}, {500001.0, 4330001.0, 211.0}};
  c.normals = {{0, 0, 1}, {0.6f, 0, 0.8f}};
  c.colors = {{1, 2, 3}, {250, 251, 252}};
  c.fields.push_back({"sigma_m", {0.01, 0.1 / 3.0}, ValueType::Float64});
  write_cloud(dir / "c.csv", c);
  const PointCloud r = read_cloud(dir / "c.csv");
  EXPECT_EQ(r.frame, c.frame);
  EXPECT_EQ(r.positions, c.positions);
  EXPECT_EQ(r.normals, c.normals);
  EXPECT_EQ(r.colors, c.colors);
  ASSERT_NE(r.field("sigma_m"), nullptr);
  EXPECT_EQ(r.field("sigma_m")->values, c.fields[0].values);  // shortest round-trip formatting
  write_cloud(dir / "c.xyz", c);
  EXPECT_EQ(read_cloud(dir / "c.xyz").positions, c.positions);
}

TEST(CsvCloud, HeaderlessXyzAndCloudCompareHeader) {
  TempDir dir;
  test::write_file(dir / "a.xyz", "1 2 3 7\n4 5 6 8\n");
  PointCloud a = read_cloud(dir / "a.xyz");
  ASSERT_EQ(a.size(), 2u);
  ASSERT_NE(a.field("field3"), nullptr);
  EXPECT_EQ(a.field("field3")->values, (std::vector<double>{7, 8}));
  test::write_file(dir / "b.txt", "//X,Y,Z,Intensity\n1,2,3,0.5\n");
  PointCloud b = read_cloud(dir / "b.txt");
  ASSERT_NE(b.field("intensity"), nullptr);
  EXPECT_EQ(b.positions[0], Eigen::Vector3d(1, 2, 3));
}

TEST(CsvCloud, NonNumericFieldNamesLine) {
  TempDir dir;
  test::write_file(dir / "c.csv", "x,y,z\n1,2,3\n# comment\n4,abc,6\n");
  PITLAB_EXPECT_INPUT_ERROR(read_cloud(dir / "c.csv"), "c.csv:4:3", "column 'y'", "'abc' is not a number");
}

TEST(CsvCloud, NanCoordinateRejectedUnlessDropped) {
  TempDir dir;
  test::write_file(dir / "c.csv", "x,y,z\n1,2,3\nnan,2,3\n4,5,inf\n7,8,9\n");
  PITLAB_EXPECT_INPUT_ERROR(read_cloud(dir / "c.csv"), "c.csv:3", "NaN or infinite");
  CloudReadOptions o;
  o.drop_invalid = true;
  EXPECT_EQ(read_cloud(dir / "c.csv", o).size(), 2u);
}

TEST(CsvCloud, WrongFieldCountAndMissingColumns) {
  TempDir dir;
  test::write_file(dir / "c.csv", "x,y,z\n1,2,3\n4,5\n");
  PITLAB_EXPECT_INPUT_ERROR(read_cloud(dir / "c.csv"), "c.csv:3", "expected 3 fields, found 2");
  test::write_file(dir / "d.csv", "x,y,h\n1,2,3\n");
  PITLAB_EXPECT_INPUT_ERROR(read_cloud(dir / "d.csv"), "d.csv:1", "x, y and z");
  PITLAB_EXPECT_INPUT_ERROR(read_cloud(dir / "d.e57"), "d.e57", "unknown point-cloud extension");
  PITLAB_EXPECT_INPUT_ERROR(read_cloud(dir / "d.laz"), "d.laz", "LASzip");
}

TEST(GcpCsv, RoundTrip) {
  TempDir dir;
  GcpSet s;
  s.frame = Frame::utm(35, true);
  s.points.push_back({"G1", GcpRole::Control, {500000.0, 4330000.0, 200.0}, {0.025, 0.025, 0.05}});
  s.points.push_back({"C7", GcpRole::Check, {500100.5, 4330050.25, 201.125}, {0.02, 0.03, 0.05}});
  write_gcp_csv(dir / "g.csv", s);
  const GcpSet r = read_gcp_csv(dir / "g.csv");
  EXPECT_EQ(r.frame, s.frame);
  ASSERT_EQ(r.points.size(), 2u);
  EXPECT_EQ(r.points[1].id, "C7");
  EXPECT_EQ(r.points[1].role, GcpRole::Check);
  EXPECT_EQ(r.points[1].position, s.points[1].position);
  EXPECT_EQ(r.points[1].sigma_m, s.points[1].sigma_m);
  EXPECT_EQ(r.with_role(GcpRole::Control).size(), 1u);
  EXPECT_NE(r.find("G1"), nullptr);
}

TEST(GcpCsv, BadInput) {
  TempDir dir;
  const std::string header = "id,role,x,y,z,sx,sy,sz\n";
  test::write_file(dir / "dup.csv", header + "A,control,1,2,3,0.02,0.02,0.05\nB,check,1,2,3,0.02,0.02,0.05\nA,check,4,5,6,0.02,0.02,0.05\n");
  PITLAB_EXPECT_INPUT_ERROR(read_gcp_csv(dir / "dup.csv"), "dup.csv:4:1", "duplicate id 'A' (first on line 2)");
  test::write_file(dir / "role.csv", header + "A,tie,1,2,3,0.02,0.02,0.05\n");
  PITLAB_EXPECT_INPUT_ERROR(read_gcp_csv(dir / "role.csv"), "role.csv:2:3", "role 'tie'");
  test::write_file(dir / "nan.csv", header + "A,control,1,nan,3,0.02,0.02,0.05\n");
  PITLAB_EXPECT_INPUT_ERROR(read_gcp_csv(dir / "nan.csv"), "nan.csv:2", "column 'y'", "NaN");
  test::write_file(dir / "sig.csv", header + "A,control,1,2,3,0.02,-0.02,0.05\n");
  PITLAB_EXPECT_INPUT_ERROR(read_gcp_csv(dir / "sig.csv"), "sig.csv:2", "column 'sy'", ">= 0");
  test::write_file(dir / "hdr.csv", "id,x,y,z\n");
  PITLAB_EXPECT_INPUT_ERROR(read_gcp_csv(dir / "hdr.csv"), "hdr.csv:1", "header must be");
  test::write_file(dir / "frame.csv", "# frame: Lambert93\n" + header);
  PITLAB_EXPECT_INPUT_ERROR(read_gcp_csv(dir / "frame.csv"), "frame.csv", "unknown frame");
  // A coordinate beyond a double's range was read as 0 (a GCP at the origin): now an error.
  test::write_file(dir / "big.csv", header + "A,control,1e400,2,3,0.02,0.02,0.05\n");
  PITLAB_EXPECT_INPUT_ERROR(read_gcp_csv(dir / "big.csv"), "big.csv:2:11", "column 'x'", "'1e400' is beyond the range of a double");
}

// Numbers at a double's limits: overflow is refused (not 0, not infinity), underflow rounds to
// the nearest double as strtod does (1e-400 is 0, 4e-320 a subnormal), text and partial numbers
// are not numbers.
TEST(ParseDouble, RangeLimits) {
  bool big = false;
  EXPECT_FALSE(parse_double("1e999", &big).has_value());
  EXPECT_TRUE(big);
  EXPECT_FALSE(parse_double("-1e309", &big).has_value());
  EXPECT_TRUE(big);
  EXPECT_EQ(parse_double("1e-400", &big), 0.0);
  EXPECT_FALSE(big);
  EXPECT_GT(*parse_double("4e-320"), 0.0);
  EXPECT_EQ(parse_double("1.7976931348623157e308"), 1.7976931348623157e308);
  EXPECT_EQ(parse_double("-2.5"), -2.5);
  EXPECT_FALSE(parse_double("2.5x").has_value());
  EXPECT_FALSE(parse_double("").has_value());
  EXPECT_FALSE(parse_double("+1").has_value());
}

TEST(CsvCloud, HeaderWithoutPointsIsAnError) {
  TempDir dir;
  test::write_file(dir / "h.csv", "x,y,z\n# nothing measured\n");
  PITLAB_EXPECT_INPUT_ERROR(read_cloud(dir / "h.csv"), "h.csv", "a header and no points");
  test::write_file(dir / "n.csv", "x,y,z\nnan,1,2\n");
  CloudReadOptions drop;
  drop.drop_invalid = true;
  PITLAB_EXPECT_INPUT_ERROR(read_cloud(dir / "n.csv", drop), "n.csv", "no points: all 1 have a NaN");
}

TEST(CsvCloud, OutOfRangeValueIsAnErrorNotZero) {
  TempDir dir;
  test::write_file(dir / "c.csv", "x,y,z\n1,2,3\n4,1e999,6\n");
  PITLAB_EXPECT_INPUT_ERROR(read_cloud(dir / "c.csv"), "c.csv:3:3", "column 'y'", "'1e999' is beyond the range of a double");
}

// The datum sigma of a control set: the standard error of a weighted mean, by hand. Four control
// points of (2, 2, 5) cm: sigma / sqrt(4) = (1, 1, 2.5) cm; check points do not count; a fifth
// control point of 1 cm vertical weighs 1/0.01^2 = 10000 against 4 x 400: sz = (11600)^-1/2.
TEST(GcpSet, DatumSigmaIsTheStandardErrorOfTheControl) {
  GcpSet s;
  for (int i = 0; i < 4; ++i) s.points.push_back({"G" + std::to_string(i), GcpRole::Control, Eigen::Vector3d(i, 0, 0), Eigen::Vector3d(0.02, 0.02, 0.05)});
  s.points.push_back({"C1", GcpRole::Check, Eigen::Vector3d::Zero(), Eigen::Vector3d(0.001, 0.001, 0.001)});
  const auto d = datum_sigma(s);
  ASSERT_TRUE(d);
  EXPECT_NEAR(d->x(), 0.01, 1e-12);
  EXPECT_NEAR(d->y(), 0.01, 1e-12);
  EXPECT_NEAR(d->z(), 0.025, 1e-12);
  s.points.push_back({"G9", GcpRole::Control, Eigen::Vector3d::Zero(), Eigen::Vector3d(0.02, 0.02, 0.01)});
  EXPECT_NEAR(datum_sigma(s)->z(), 1.0 / std::sqrt(11600.0), 1e-12);
  const std::vector<std::string> used{"G0", "G1"};  // e.g. the others rejected by snooping
  EXPECT_NEAR(datum_sigma(s, &used)->z(), 0.05 / std::sqrt(2.0), 1e-12);
  GcpSet none;
  none.points.push_back({"G1", GcpRole::Control, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()});
  EXPECT_FALSE(datum_sigma(none)) << "no stated sigma: no datum sigma";
}

TEST(PolygonIo, CsvAndGeoJsonAgree) {
  TempDir dir;
  Polygon p;
  p.frame = Frame::enu({39.13, 27.58, 250.0});
  p.outer = {{0, 0}, {100, 0}, {100, 50}, {0, 50}};
  p.holes = {{{10, 10}, {20, 10}, {20, 20}, {10, 20}}};
  write_polygon_csv(dir / "p.csv", p);
  write_polygon_geojson(dir / "p.geojson", p);
  for (const char* name : {"p.csv", "p.geojson"}) {
    const Polygon r = read_polygon(dir / name);
    EXPECT_EQ(r.frame, p.frame) << name;
    EXPECT_EQ(r.outer, p.outer) << name;
    ASSERT_EQ(r.holes.size(), 1u) << name;
    EXPECT_DOUBLE_EQ(r.area(), 5000.0 - 100.0) << name;
  }
}

TEST(PolygonIo, GeoJsonFeatureCollectionInWgs84) {
  TempDir dir;
  test::write_file(dir / "m.geojson", R"({"type":"FeatureCollection","features":[{"type":"Feature","properties":{},
    "geometry":{"type":"Polygon","coordinates":[[[27.5,39.1],[27.6,39.1],[27.6,39.2],[27.5,39.1]]]}}]})");
  const Polygon r = read_polygon(dir / "m.geojson");
  EXPECT_EQ(r.frame, Frame::wgs84());  // RFC 7946 default
  EXPECT_EQ(r.outer.size(), 3u);       // closing vertex removed
}

TEST(PolygonIo, BadInput) {
  TempDir dir;
  test::write_file(dir / "bow.csv", "x,y\n0,0\n10,10\n10,0\n0,10\n");
  PITLAB_EXPECT_INPUT_ERROR(read_polygon(dir / "bow.csv"), "bow.csv", "self-intersecting");
  test::write_file(dir / "two.csv", "x,y\n0,0\n10,10\n");
  PITLAB_EXPECT_INPUT_ERROR(read_polygon(dir / "two.csv"), "two.csv", "at least 3");
  test::write_file(dir / "bad.geojson", R"({"type":"Polygon","coordinates":[[[0,0],[1,0],)");
  PITLAB_EXPECT_INPUT_ERROR(read_polygon(dir / "bad.geojson"), "bad.geojson", "malformed JSON");
  test::write_file(dir / "pt.geojson", R"({"type":"Point","coordinates":[0,0]})");
  PITLAB_EXPECT_INPUT_ERROR(read_polygon(dir / "pt.geojson"), "pt.geojson", "expected a GeoJSON Polygon");
  PITLAB_EXPECT_INPUT_ERROR(read_polygon(dir / "missing.geojson"), "missing.geojson", "no such file");
}

}  // namespace
}  // namespace pitlab
