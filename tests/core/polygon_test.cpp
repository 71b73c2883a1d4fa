// Polygon area, containment and validity against hand-computed shapes.
#include "pitlab/core/point_cloud.hpp"
#include "pitlab/core/polygon.hpp"
#include "pitlab/core/image_list.hpp"
#include "pitlab/core/ply.hpp"
#include "pitlab/core/colmap_io.hpp"
#include "pitlab/core/opensfm_io.hpp"
#include "pitlab/core/polygon_io.hpp"
#include "test_util.hpp"

namespace pitlab {
namespace {

TEST(Polygon, AreaAndContainment) {
  Polygon p;
  p.outer = {{0, 0}, {4, 0}, {4, 3}, {0, 3}};  // 12 m^2
  p.holes = {{{1, 1}, {2, 1}, {2, 2}}};         // triangle of 0.5 m^2
  EXPECT_DOUBLE_EQ(p.area(), 11.5);
  EXPECT_TRUE(p.contains({3.5, 2.5}));
  EXPECT_FALSE(p.contains({1.8, 1.2}));  // inside the hole
  EXPECT_FALSE(p.contains({5, 1}));
  EXPECT_EQ(p.problem(), "");
  // Clockwise orientation gives the same area.
  Polygon cw;
  cw.outer = {{0, 0}, {0, 3}, {4, 3}, {4, 0}};
  EXPECT_DOUBLE_EQ(cw.area(), 12.0);
}

TEST(Polygon, Problems) {
  Polygon bow;
  bow.outer = {{0, 0}, {1, 1}, {1, 0}, {0, 1}};
  EXPECT_THAT(bow.problem(), ::testing::HasSubstr("self-intersecting"));
  Polygon flat;
  flat.outer = {{0, 0}, {1, 1}, {2, 2}};
  EXPECT_THAT(flat.problem(), ::testing::HasSubstr("zero area"));
  Polygon nan;
  nan.outer = {{0, 0}, {1, 0}, {std::nan(""), 1}};
  EXPECT_THAT(nan.problem(), ::testing::HasSubstr("not finite"));
}

TEST(PointCloud, SelectCopiesOnlyTheSelection) {
  PointCloud c;
  c.positions = {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}, {3, 3, 3}};
  c.colors = {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}, {3, 3, 3}};
  c.add_field("s").values = {10, 11, 12, 13};
  const std::vector<std::size_t> idx = {3, 1};
  const PointCloud s = c.select(idx);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s.positions[0], Eigen::Vector3d(3, 3, 3));
  EXPECT_EQ(s.colors[1], (Rgb8{1, 1, 1}));
  EXPECT_EQ(s.field("s")->values, (std::vector<double>{13, 11}));
  EXPECT_FALSE(s.has_normals());
  const Bounds3 b = c.bounds();
  EXPECT_EQ(b.min, Eigen::Vector3d::Zero());
  EXPECT_EQ(b.max, Eigen::Vector3d::Constant(3));
  c.normals.resize(2);
  EXPECT_THROW(c.check(), Error);
}

}  // namespace
}  // namespace pitlab

namespace pitlab {
namespace {

// Inputs the fuzz targets (tests/fuzz) found mishandled, each now one InputError naming the file:
// a polygon CSV whose ring number jumps (it allocated every ring before it: 2 GB for 1e8), GeoJSON
// whose members have the wrong JSON types (nlohmann's type_error escaped), an image list with a
// longitude out of range (std::invalid_argument escaped), a PLY colour beyond a byte (undefined
// conversion; it saturates).
TEST(FuzzFindings, EachIsAnInputError) {
  test::TempDir dir;
  test::write_file(dir / "p.csv", "x,y,ring\n0,0,0\n1,0,0\n1,1,0\n0.2,0.2,100000000\n");
  PITLAB_EXPECT_INPUT_ERROR(read_polygon(dir / "p.csv"), "p.csv:5", "ring 100000000 before ring 1");
  test::write_file(dir / "a.geojson", "[1, 2]");
  PITLAB_EXPECT_INPUT_ERROR(read_polygon(dir / "a.geojson"), "a.geojson", "holds an object");
  test::write_file(dir / "t.geojson", R"({"type": 5, "coordinates": [[[0, 0], [1, 0], [1, 1]]]})");
  PITLAB_EXPECT_INPUT_ERROR(read_polygon(dir / "t.geojson"), "t.geojson", "expected a GeoJSON Polygon, found '(none)'");
  test::write_file(dir / "n.geojson", R"({"type": "Polygon"})");
  PITLAB_EXPECT_INPUT_ERROR(read_polygon(dir / "n.geojson"), "n.geojson", "no coordinates");
  test::write_file(dir / "images.csv", "name,lat_deg,lon_deg,h_m\na.jpg,47,800001,500\n");
  PITLAB_EXPECT_INPUT_ERROR(read_image_list(dir / "images.csv"), "images.csv:2", "longitude 800001 outside [-180, 180]");
  // Positions in a site's own grid are kept in it (issue 27: they were refused); an unnamed one
  // is still refused, naming the forms a frame can take.
  test::write_file(dir / "local.csv", "# frame: LOCAL(Mine Grid)\nname,x_m,y_m,z_m\na.jpg,5012.5,8120.25,412.0\n");
  const ImageList local = read_image_list(dir / "local.csv");
  EXPECT_EQ(local.frame, Frame::local("Mine Grid"));
  ASSERT_EQ(local.images.size(), 1u);
  ASSERT_TRUE(local.images[0].position);
  EXPECT_EQ(*local.images[0].position, Eigen::Vector3d(5012.5, 8120.25, 412.0));
  test::write_file(dir / "unnamed.csv", "# frame: local\nname,x_m,y_m,z_m\na.jpg,1,2,3\n");
  PITLAB_EXPECT_INPUT_ERROR(read_image_list(dir / "unnamed.csv"), "unnamed.csv", "LOCAL(name)");
  test::write_file(dir / "c.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
                                  "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n1 2 3 1e10 -5 nan\n");
  const PointCloud c = read_ply(dir / "c.ply");
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c.colors[0].r, 255);
  EXPECT_EQ(c.colors[0].g, 0);
  EXPECT_EQ(c.colors[0].b, 0);
  // The 5-minute runs of 2026-12-22: a JSON number beyond a double (nlohmann's out_of_range
  // escaped) and a COLMAP id of 1.1e31 cast to an integer (undefined behaviour).
  test::write_file(dir / "big.geojson", R"({"type": "Polygon", "coordinates": [[[0, 0], [8888888888888888088888881800715437e529, 0], [1, 1]]]})");
  PITLAB_EXPECT_INPUT_ERROR(read_polygon(dir / "big.geojson"), "big.geojson", "malformed JSON");
  std::filesystem::create_directories(dir / "model");
  test::write_file(dir / "model/cameras.txt", "1 PINHOLE 640 480 800 800 320 240\n");
  test::write_file(dir / "model/images.txt", "1 1 0 0 0 0 0 0 1 a.jpg\n10 20 7\n");
  test::write_file(dir / "model/points3D.txt", "11111111111111111111111111111111 1 2 3 255 0 0 0.5 1 0\n");
  PITLAB_EXPECT_INPUT_ERROR(read_colmap_text(dir / "model"), "points3D.txt:1", "POINT3D_ID");
  test::write_file(dir / "model/points3D.txt", "7 1 2 3 255 0 0 0.5 1e31 0\n");
  PITLAB_EXPECT_INPUT_ERROR(read_colmap_text(dir / "model"), "points3D.txt:1", "IMAGE_ID");
  test::write_file(dir / "model/points3D.txt", "7 1 2 3 255 0 0 0.5 1 0\n");
  test::write_file(dir / "model/images.txt", "1 1 0 0 0 0 0 0 1 a.jpg\n10 20 1e31\n");
  PITLAB_EXPECT_INPUT_ERROR(read_colmap_text(dir / "model"), "images.txt:2", "POINT3D_ID");
  // The 10-minute runs of 2026-12-25: an OpenSfM camera whose projection_type is a number
  // (nlohmann's type_error escaped from a defaulted read).
  test::write_file(dir / "reconstruction.json",
                   R"([{"cameras": {"c": {"projection_type": 0.01, "width": 640, "height": 480, "focal": 0.8}}, "shots": {}, "points": {}}])");
  PITLAB_EXPECT_INPUT_ERROR(read_opensfm(dir / "reconstruction.json", {}), "reconstruction.json", "not a string");
}

}  // namespace
}  // namespace pitlab
