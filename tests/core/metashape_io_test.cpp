// Agisoft Metashape's camera export (core/metashape_io.hpp) written here from the manual's frame
// camera model (Appendix C: x' = x (1 + K1 r^2 + K2 r^4 + K3 r^6) + P1 (r^2 + 2 x^2) + 2 P2 x y,
// y' = y (...) + P2 (r^2 + 2 y^2) + 2 P1 x y; u = w / 2 + cx + x' (f + B1), v = h / 2 + cy + y' f,
// the image's top-left corner at (0, 0)) for two cameras of known pose and two markers of known
// position: read back, pitlab's camera and poses must reproduce each marker projection the file
// holds (1e-6 px), the P1 / P2 swap, B1 and the half-pixel shift included.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <fmt/format.h>

#include "pitlab/core/error.hpp"
#include "pitlab/core/metashape_io.hpp"
#include "test_util.hpp"

namespace pitlab {
namespace {

TEST(MetashapeXml, CamerasAndMarkersFollowMetashapesFrameModel) {
  test::TempDir dir;
  const int w = 5472, h = 3648;
  const double f = 3666.7, cx = 12.5, cy = -20.25, b1 = 1.75, k1 = -0.012, k2 = 0.013, k3 = -0.002, P1 = 3e-4, P2 = -2e-4;
  std::vector<Eigen::Matrix4d> T;
  for (int i = 0; i < 2; ++i) {
    Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
    t.topLeftCorner<3, 3>() = (Eigen::AngleAxisd(0.3 * i, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(3.05, Eigen::Vector3d::UnitX())).toRotationMatrix();
    t.topRightCorner<3, 1>() = Eigen::Vector3d(4.0 * i, -1.0, 60.0);
    T.push_back(t);
  }
  const std::vector<Eigen::Vector3d> marks = {{1.0, 2.0, 0.5}, {-6.0, 3.5, -0.25}};
  auto project = [&](const Eigen::Matrix4d& t, const Eigen::Vector3d& X) {
    const Eigen::Vector3d c = t.topLeftCorner<3, 3>().transpose() * (X - t.topRightCorner<3, 1>());
    const double x = c.x() / c.z(), y = c.y() / c.z(), r2 = x * x + y * y, rad = 1 + k1 * r2 + k2 * r2 * r2 + k3 * r2 * r2 * r2;
    const double xd = x * rad + P1 * (r2 + 2 * x * x) + 2 * P2 * x * y, yd = y * rad + P2 * (r2 + 2 * y * y) + 2 * P1 * x * y;
    return Eigen::Vector2d(0.5 * w + cx + xd * (f + b1), 0.5 * h + cy + yd * f);
  };
  std::string xml = fmt::format(R"XML(<?xml version="1.0" encoding="UTF-8"?>
<document version="1.5.0">
  <chunk label="Chunk 1" enabled="true">
    <sensors next_id="1">
      <sensor id="0" label="FC6310S (8.8mm)" type="frame">
        <resolution width="{0}" height="{1}"/>
        <calibration type="frame" class="initial"><resolution width="{0}" height="{1}"/><f>3600</f></calibration>
        <calibration type="frame" class="adjusted">
          <resolution width="{0}" height="{1}"/>
          <f>{2}</f><cx>{3}</cx><cy>{4}</cy><b1>{5}</b1><k1>{6}</k1><k2>{7}</k2><k3>{8}</k3><p1>{9}</p1><p2>{10}</p2>
        </calibration>
      </sensor>
    </sensors>
    <cameras next_id="3" next_group_id="1">
)XML",
                                w, h, f, cx, cy, b1, k1, k2, k3, P1, P2);
  for (int i = 0; i < 2; ++i) {
    std::string t;
    for (int k = 0; k < 16; ++k) t += fmt::format("{}{:.17g}", k ? " " : "", T[static_cast<std::size_t>(i)](k / 4, k % 4));
    xml += fmt::format("      <group id=\"0\" label=\"Folder\"><camera id=\"{}\" sensor_id=\"0\" label=\"DJI_000{}\"><transform>{}</transform></camera></group>\n", i, i + 1, t);
  }
  xml += "      <camera id=\"2\" sensor_id=\"0\" label=\"DJI_0003\"/>\n    </cameras>\n    <markers>\n";
  for (int k = 0; k < 2; ++k) xml += fmt::format("      <marker id=\"{0}\" label=\"GCP{0}\"><reference x=\"{1}\" y=\"{2}\" z=\"{3}\" enabled=\"true\"/></marker>\n", k, 1000 + k, 2000 + k, 100 + k);
  xml += "    </markers>\n    <frames><frame id=\"0\"><markers>\n";
  for (int k = 0; k < 2; ++k) {
    xml += fmt::format("      <marker marker_id=\"{}\">", k);
    for (int i = 0; i < 2; ++i) {
      const Eigen::Vector2d p = project(T[static_cast<std::size_t>(i)], marks[static_cast<std::size_t>(k)]);
      xml += fmt::format("<location camera_id=\"{}\" pinned=\"true\" x=\"{:.17g}\" y=\"{:.17g}\"/>", i, p.x(), p.y());
    }
    xml += "</marker>\n";
  }
  xml += "    </markers></frame></frames>\n    <transform><rotation>1 0 0 0 1 0 0 0 1</rotation><translation>4e6 1e6 4.8e6</translation><scale>2.5</scale></transform>\n"
         "    <reference>LOCAL_CS[\"Local Coordinates (m)\"]</reference>\n  </chunk>\n</document>\n";
  test::write_file(dir / "cameras.xml", xml);
  const MetashapeModel m = read_metashape_xml(dir / "cameras.xml");
  ASSERT_EQ(m.sensors.size(), 1u);
  ASSERT_EQ(m.cameras.size(), 3u);
  EXPECT_FALSE(m.cameras[2].transform.has_value());  // not aligned
  EXPECT_DOUBLE_EQ(m.sensors[0].f, f);                 // the adjusted calibration, not the initial
  EXPECT_DOUBLE_EQ(m.scale, 2.5);
  EXPECT_EQ(m.cameras[1].label, "DJI_0002");
  ASSERT_EQ(m.markers.size(), 2u);
  ASSERT_TRUE(m.markers[1].reference.has_value());
  EXPECT_DOUBLE_EQ(m.markers[1].reference->z(), 101);
  const Camera cam = camera_of(m.sensors[0]);
  EXPECT_DOUBLE_EQ(cam.cx_px, 0.5 * w + cx - 0.5);
  for (std::size_t k = 0; k < 2; ++k) {
    ASSERT_EQ(m.markers[k].projections.size(), 2u);
    for (const auto& [id, xy] : m.markers[k].projections) {
      const Pose p = pose_of(m.cameras[static_cast<std::size_t>(id)]);
      const auto px = cam.project(p.cam_from_world_point(marks[k]));
      ASSERT_TRUE(px.has_value());
      EXPECT_LT((*px - pixel_of_metashape(xy)).norm(), 1e-6) << "marker " << k << " camera " << id;
    }
  }

  auto refused = [&](const std::string& text, std::vector<std::string> parts) {
    test::write_file(dir / "x.xml", text);
    try {
      read_metashape_xml(dir / "x.xml");
      ADD_FAILURE() << "accepted: " << parts.front();
    } catch (const InputError& e) {
      for (const auto& p : parts) EXPECT_THAT(e.what(), ::testing::HasSubstr(p));
    }
  };
  const std::string sensor = R"(<sensors><sensor id="0" type="frame"><resolution width="100" height="80"/><calibration class="adjusted"><f>90</f></calibration></sensor></sensors>)";
  refused("<document><chunk>", {"x.xml", "malformed XML"});
  refused("<document/>", {"document/chunk", "missing"});
  refused(R"(<document><chunk><sensors><sensor id="0" type="spherical"/></sensors></chunk></document>)", {"sensor 0", "spherical"});
  refused(R"(<document><chunk><sensors><sensor id="0" type="frame"><resolution width="100" height="80"/><calibration><f>90</f><b2>0.5</b2></calibration></sensor></sensors></chunk></document>)",
          {"sensor 0/calibration/b2", "skew"});
  refused("<document><chunk>" + sensor + R"(<cameras><camera id="4" sensor_id="1" label="a"/></cameras></chunk></document>)", {"camera 4", "sensor 1"});
  refused("<document><chunk>" + sensor + R"(<cameras><camera id="4" sensor_id="0" label="a"><transform>1 0 0 0 0 1 0 0 0 0 1</transform></camera></cameras></chunk></document>)",
          {"camera 4/transform", "11 numbers"});
  refused("<document><chunk>" + sensor + R"(<cameras><camera id="4" sensor_id="0" label="a"><transform>2 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1</transform></camera></cameras></chunk></document>)",
          {"camera 4/transform", "rigid"});
  refused("<document><chunk>" + sensor + R"(<cameras><camera id="4" sensor_id="0" label="a"><transform>1 0 0 0 0 1 0 0 0 0 1 nan 0 0 0 1</transform></camera></cameras></chunk></document>)",
          {"camera 4/transform", "'nan'"});
}

}  // namespace
}  // namespace pitlab
