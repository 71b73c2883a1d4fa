// ASPRS LAS: files built byte by byte here from the specification's tables (LAS 1.4 R15: the
// public header block, table 3; VLR headers, table 15; point formats 3 and 6, tables 11 and 14;
// the GeoKeyDirectoryTag of GeoTIFF 1.0, section 2.4), not by pitlab's writer, read back with
// their known coordinates; then the writer's round trip and the refusals.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <string>

#include "pitlab/core/error.hpp"
#include "pitlab/core/las.hpp"
#include "pitlab/core/raster_io.hpp"
#include "test_util.hpp"

namespace pitlab {
namespace {
using test::TempDir;

template <typename T>
void put(std::string& b, std::size_t at, T v) {
  if (b.size() < at + sizeof v) b.resize(at + sizeof v, '\0');
  std::memcpy(b.data() + at, &v, sizeof v);
}
template <typename T>
void add(std::string& b, T v) {
  put(b, b.size(), v);
}
void add_vlr(std::string& b, const std::string& user, std::uint16_t record, const std::string& data) {
  add<std::uint16_t>(b, 0);
  std::string u = user;
  u.resize(16, '\0');
  b += u;
  add<std::uint16_t>(b, record);
  add<std::uint16_t>(b, static_cast<std::uint16_t>(data.size()));
  b += std::string(32, '\0');
  b += data;
}

// A LAS 1.minor header of `size` bytes: point format, record length, legacy count, scale 0.01 and
// offset (500000, 4000000, 100).
std::string header(int minor, std::size_t size, int format, int record_length, std::uint32_t legacy_count, std::uint32_t vlrs) {
  std::string b(size, '\0');
  std::memcpy(b.data(), "LASF", 4);
  put<std::uint8_t>(b, 24, 1);
  put<std::uint8_t>(b, 25, static_cast<std::uint8_t>(minor));
  put<std::uint16_t>(b, 94, static_cast<std::uint16_t>(size));
  put<std::uint32_t>(b, 100, vlrs);
  put<std::uint8_t>(b, 104, static_cast<std::uint8_t>(format));
  put<std::uint16_t>(b, 105, static_cast<std::uint16_t>(record_length));
  put<std::uint32_t>(b, 107, legacy_count);
  for (int k = 0; k < 3; ++k) put<double>(b, 131 + 8 * static_cast<std::size_t>(k), 0.01);
  put<double>(b, 155, 500000.0);
  put<double>(b, 163, 4000000.0);
  put<double>(b, 171, 100.0);
  return b;
}

// LAS 1.2, point format 3 (GPS time and RGB, 34 bytes), its CRS as a GeoKeyDirectory naming
// EPSG:32633 (UTM 33N): two points.
std::string las12_format3() {
  std::string keys;
  for (std::uint16_t v : {1, 1, 0, 2, 1024, 0, 1, 1, 3072, 0, 1, 32633}) add<std::uint16_t>(keys, v);
  std::string b = header(2, 227, 3, 34, 2, 1);
  add_vlr(b, "LASF_Projection", 34735, keys);
  put<std::uint32_t>(b, 96, static_cast<std::uint32_t>(b.size()));
  auto point = [&](std::int32_t x, std::int32_t y, std::int32_t z, std::uint16_t intensity, std::uint8_t cls, double gps, std::uint16_t r,
                   std::uint16_t g, std::uint16_t bl) {
    std::string p(34, '\0');
    put(p, 0, x), put(p, 4, y), put(p, 8, z), put(p, 12, intensity);
    put<std::uint8_t>(p, 14, 0x11);             // return 1 of 2
    put<std::uint8_t>(p, 15, cls | 0x20);       // the synthetic flag above the class's 5 bits
    put(p, 20, gps), put(p, 28, r), put(p, 30, g), put(p, 32, bl);
    b += p;
  };
  point(100, 200, 300, 1234, 2, 12345.5, 65535, 32896, 0);
  point(-50, 0, -10000, 7, 6, 12346.0, 0, 65535, 257);
  return b;
}

TEST(Las, ReadsAFormat3FileOfTheSpecificationsLayout) {
  TempDir dir;
  test::write_file(dir / "a.las", las12_format3());
  const PointCloud c = read_las(dir / "a.las");
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c.frame, Frame::utm(33, true));
  // x = X scale + offset: 100 x 0.01 + 500000.
  EXPECT_NEAR(c.positions[0].x(), 500001.00, 1e-9);
  EXPECT_NEAR(c.positions[0].y(), 4000002.00, 1e-9);
  EXPECT_NEAR(c.positions[0].z(), 103.00, 1e-9);
  EXPECT_NEAR(c.positions[1].x(), 499999.50, 1e-9);
  EXPECT_NEAR(c.positions[1].z(), 0.00, 1e-9);
  EXPECT_EQ(c.field("intensity")->values[0], 1234);
  EXPECT_EQ(c.field("classification")->values[0], 2);  // the flag bits are not the class
  EXPECT_EQ(c.field("classification")->values[1], 6);
  EXPECT_EQ(c.field("return_number")->values[0], 1);
  EXPECT_EQ(c.field("number_of_returns")->values[0], 2);
  EXPECT_EQ(c.field("gps_time")->values[1], 12346.0);
  ASSERT_TRUE(c.has_colors());
  EXPECT_EQ(c.colors[0], (Rgb8{255, 128, 0}));  // 16-bit / 257
  EXPECT_EQ(c.colors[1], (Rgb8{0, 255, 1}));
}

// LAS 1.4, point format 6 (30 bytes), the count in the 64-bit field with the legacy count 0, the
// CRS as OGC WKT (VLR 2112; GDAL's WKT of UTM 32N).
TEST(Las, ReadsALas14Format6FileWithWkt) {
  TempDir dir;
  std::string b = header(4, 375, 6, 30, 0, 1);
  put<std::uint16_t>(b, 6, 16);  // global encoding: WKT
  add_vlr(b, "LASF_Projection", 2112, crs_wkt(Frame::utm(32, true)) + '\0');
  put<std::uint32_t>(b, 96, static_cast<std::uint32_t>(b.size()));
  put<std::uint64_t>(b, 247, 3);
  for (int i = 0; i < 3; ++i) {
    std::string p(30, '\0');
    put<std::int32_t>(p, 0, 1000 * i), put<std::int32_t>(p, 4, 0), put<std::int32_t>(p, 8, 0);
    put<std::uint8_t>(p, 14, 0x11);
    put<std::uint8_t>(p, 16, 9);  // water
    put<double>(p, 22, 1.5 * i);
    b += p;
  }
  test::write_file(dir / "b.las", b);
  const PointCloud c = read_las(dir / "b.las");
  ASSERT_EQ(c.size(), 3u);
  EXPECT_EQ(c.frame, Frame::utm(32, true));
  EXPECT_NEAR(c.positions[2].x(), 500020.0, 1e-9);
  EXPECT_EQ(c.field("classification")->values[1], 9);
  EXPECT_EQ(c.field("gps_time")->values[2], 3.0);
  EXPECT_FALSE(c.has_colors());
}

// The writer's file read back: positions within half the 0.1 mm scale, colours, intensity and
// classification kept, the frame (ENU, UTM, WGS84 in degrees) as written.
TEST(Las, WriteReadRoundTrip) {
  TempDir dir;
  for (const Frame& f : {Frame::enu({47.5, 19.04, 110}), Frame::utm(34, false), Frame::wgs84(), Frame::local("Mine Grid 2019")}) {
    PointCloud c;
    c.frame = f;
    const bool deg = f.kind() == FrameKind::Wgs84;
    for (int i = 0; i < 100; ++i) {
      const double x = deg ? 19.0 + 1e-5 * i : 500000.123456 + 1.1 * i, y = deg ? 47.5 - 2e-5 * i : 6000000.0 - 0.7 * i;
      c.positions.emplace_back(x, y, 100.0 + 0.01234 * i);
      c.colors.push_back({static_cast<std::uint8_t>(i), static_cast<std::uint8_t>(255 - i), 7});
    }
    c.add_field("intensity").values.assign(100, 321);
    c.add_field("classification").values.assign(100, 2);
    write_las(dir / "r.las", c);
    const PointCloud r = read_las(dir / "r.las");
    ASSERT_EQ(r.size(), c.size());
    EXPECT_EQ(r.frame, f);
    for (std::size_t i = 0; i < c.size(); ++i) {
      EXPECT_NEAR(r.positions[i].x(), c.positions[i].x(), deg ? 1e-9 : 5.1e-5);
      EXPECT_NEAR(r.positions[i].y(), c.positions[i].y(), deg ? 1e-9 : 5.1e-5);
      EXPECT_NEAR(r.positions[i].z(), c.positions[i].z(), 5.1e-5);
      EXPECT_EQ(r.colors[i], c.colors[i]);
    }
    EXPECT_EQ(r.field("intensity")->values[5], 321);
    EXPECT_EQ(r.field("classification")->values[5], 2);
  }
}

TEST(LasBadInput, EachIsAnInputErrorNamingTheFile) {
  TempDir dir;
  const std::string good = las12_format3();
  auto refused = [&](const std::string& bytes, const std::string& why) {
    test::write_file(dir / "x.las", bytes);
    try {
      (void)read_las(dir / "x.las");
      ADD_FAILURE() << "accepted: " << why;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("x.las"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
    }
  };
  refused("LASX" + good.substr(4), "signature");
  std::string v = good;
  put<std::uint8_t>(v, 25, 5);
  refused(v, "version 1.5");
  refused(good.substr(0, good.size() - 10), "declares 2 points");
  std::string laz = good;
  put<std::uint8_t>(laz, 104, 3 | 0x80);
  refused(laz, "LAZ");
  std::string shortrec = good;
  put<std::uint16_t>(shortrec, 105, 20);
  refused(shortrec, "under the 34");
  std::string scale = good;
  put<double>(scale, 139, 0.0);
  refused(scale, "scale");
  std::string format = good;
  put<std::uint8_t>(format, 104, 11);
  refused(format, "format 11");
  std::string offset = good;
  put<std::uint32_t>(offset, 96, 100);
  refused(offset, "inside the VLRs");
  refused(good.substr(0, 100), "header");
  std::string keys = good;
  put<std::uint16_t>(keys, 227 + 54 + 8 + 8 + 6, 9999);  // EPSG:9999 is no CRS
  refused(keys, "CRS");
  std::string none = header(2, 227, 0, 20, 0, 0);
  put<std::uint32_t>(none, 96, 227);
  refused(none, "no points");
}

}  // namespace
}  // namespace pitlab
