// Frame conversions against published reference values.
#include <GeographicLib/Geocentric.hpp>
#include <GeographicLib/LocalCartesian.hpp>
#include <GeographicLib/TransverseMercator.hpp>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>

#include "pitlab/core/error.hpp"
#include "pitlab/core/frame.hpp"
#include "pitlab/core/las.hpp"
#include "pitlab/core/raster_io.hpp"
#include "test_util.hpp"

namespace pitlab {
namespace {

double dms(double d, double m, double s) { return d + m / 60.0 + s / 3600.0; }

// EPSG Guidance Note 7-2 (IOGP 373-7-2), method 9602 "Geographic/geocentric conversions" worked
// example (WGS 84): 53°48'33.820"N 2°07'46.380"E h = 73.000 m <-> X 3771793.968 Y 140253.342
// Z 5124304.349 m. Geodetic values are published to 0.001" (up to 0.0005" = 1.5 cm of rounding),
// geocentric ones to 1 mm.
const Geodetic kEpsgPoint{dms(53, 48, 33.820), dms(2, 7, 46.380), 73.0};
const Eigen::Vector3d kEpsgEcef(3771793.968, 140253.342, 5124304.349);
constexpr double kArcsecRounding_m = 0.016;  // 0.0005" of latitude is 1.5 cm
constexpr double kMmRounding_m = 0.0006;     // half a unit of the last published digit, plus margin

TEST(Frame, GeocentricMatchesEpsgExample) {
  EXPECT_LT((ecef_from_geodetic(kEpsgPoint) - kEpsgEcef).norm(), kArcsecRounding_m);
  const Geodetic g = geodetic_from_ecef(kEpsgEcef);
  EXPECT_NEAR(g.lat_deg, kEpsgPoint.lat_deg, 0.0005 / 3600.0 + 1e-9);
  EXPECT_NEAR(g.lon_deg, kEpsgPoint.lon_deg, 0.0005 / 3600.0 + 1e-9);
  EXPECT_NEAR(g.h_m, 73.0, kMmRounding_m);
}

// EPSG GN 7-2, method 9836 "Geocentric/topocentric conversions" example: topocentric origin
// 55°N 5°E h0 = 200 m (X0 3652755.3058, Y0 319574.6799, Z0 5201547.3536); the point above gives
// U = -189013.869, V = -128642.040, W = -4220.171 m (U east, V north, W up).
TEST(Frame, LocalEnuMatchesEpsgTopocentricExample) {
  const LocalEnu enu({55.0, 5.0, 200.0});
  EXPECT_LT((ecef_from_geodetic({55.0, 5.0, 200.0}) - Eigen::Vector3d(3652755.3058, 319574.6799, 5201547.3536)).norm(), 1e-4);
  const Eigen::Vector3d uvw = enu.enu_from_ecef(kEpsgEcef);
  EXPECT_NEAR(uvw.x(), -189013.869, kMmRounding_m);
  EXPECT_NEAR(uvw.y(), -128642.040, kMmRounding_m);
  EXPECT_NEAR(uvw.z(), -4220.171, kMmRounding_m);
}

// GeoConvert(1) manual (GeographicLib 2.1): "33.3 44.4" and "38n 444140.54 3684706.36" are the
// same position; UTM published to 1 cm.
TEST(Frame, UtmMatchesGeoConvertManual) {
  const UtmCoordinate u = utm_from_geodetic({33.3, 44.4, 0.0});
  EXPECT_EQ(u.zone, 38);
  EXPECT_TRUE(u.north);
  EXPECT_NEAR(u.easting_m, 444140.54, 0.006);
  EXPECT_NEAR(u.northing_m, 3684706.36, 0.006);
  const Geodetic g = geodetic_from_utm({38, true, 444140.54, 3684706.36}, 0.0);
  EXPECT_NEAR(g.lat_deg, 33.3, 1e-7);  // 1e-7 deg = 1.1 cm, the published resolution
  EXPECT_NEAR(g.lon_deg, 44.4, 1e-7);
  EXPECT_EQ(Frame::utm_for({33.3, 44.4, 0.0}), Frame::utm(38, true));
}

// A second implementation: GeographicLib::LocalCartesian, which the issue names as the reference
// for local ENU.
TEST(Frame, LocalEnuAgreesWithLocalCartesian) {
  const Geodetic anchor{39.13, 27.58, 250.0};
  const LocalEnu enu(anchor);
  const GeographicLib::LocalCartesian lc(anchor.lat_deg, anchor.lon_deg, anchor.h_m);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> dlat(-0.01, 0.01), dh(-200.0, 500.0);
  for (int i = 0; i < 200; ++i) {
    const Geodetic g{anchor.lat_deg + dlat(rng), anchor.lon_deg + dlat(rng), anchor.h_m + dh(rng)};
    Eigen::Vector3d expected;
    lc.Forward(g.lat_deg, g.lon_deg, g.h_m, expected.x(), expected.y(), expected.z());
    EXPECT_LT((enu.enu_from_geodetic(g) - expected).norm(), 1e-8);
  }
}

// Round trips inside a 2 km site. ENU -> ECEF -> ENU must lose less than 1e-9 m (the bound;
// float64 ECEF coordinates near 6.4e6 m resolve 0.9 nm). Through geodetic degrees the floor is
// higher: one ulp of a latitude near 39 degrees is 7e-15 deg = 0.8 nm on the ground, and
// GeographicLib's Geocentric::Reverse adds a few nm, so that round trip is held to 5 nm.
TEST(Frame, EnuRoundTripsBelowOneNanometre) {
  const LocalEnu enu({39.13, 27.58, 250.0});
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> d(-1000.0, 1000.0), h(-300.0, 300.0);
  double worst_ecef = 0.0, worst_geodetic = 0.0;
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d p = test::draws(d, d, h, rng);
    worst_ecef = std::max(worst_ecef, (enu.enu_from_ecef(enu.ecef_from_enu(p)) - p).norm());
    worst_geodetic = std::max(worst_geodetic, (enu.enu_from_geodetic(enu.geodetic_from_enu(p)) - p).norm());
  }
  EXPECT_LT(worst_ecef, 1e-9);
  EXPECT_LT(worst_geodetic, 5e-9);
}

TEST(Frame, ConverterChainsThroughEcef) {
  const Frame enu = Frame::enu({39.13, 27.58, 250.0});
  const Frame utm = Frame::utm_for({39.13, 27.58, 0.0});
  EXPECT_EQ(utm, Frame::utm(35, true));
  const FrameConverter to_utm(enu, utm), back(utm, enu);
  // The anchor itself maps to the UTM coordinates of the anchor, at the anchor's height.
  const UtmCoordinate a = utm_from_geodetic({39.13, 27.58, 0.0}, 35);
  const Eigen::Vector3d anchor_utm = to_utm(Eigen::Vector3d::Zero());
  EXPECT_NEAR(anchor_utm.x(), a.easting_m, 1e-6);
  EXPECT_NEAR(anchor_utm.y(), a.northing_m, 1e-6);
  EXPECT_NEAR(anchor_utm.z(), 250.0, 1e-6);
  const Eigen::Vector3d p(512.3, -233.1, 41.7);
  EXPECT_LT((back(to_utm(p)) - p).norm(), 1e-6);  // UTM series are good to ~5 nm (Karney 2011)
  // WGS84 frame stores x = longitude, y = latitude.
  const Eigen::Vector3d ll = FrameConverter(enu, Frame::wgs84())(Eigen::Vector3d::Zero());
  EXPECT_NEAR(ll.x(), 27.58, 1e-12);
  EXPECT_NEAR(ll.y(), 39.13, 1e-12);
  EXPECT_THROW(FrameConverter(Frame::unknown(), enu), Error);
  EXPECT_TRUE(FrameConverter(Frame::unknown(), Frame::unknown()).is_identity());
}

TEST(Frame, ParseAndPrint) {
  for (const Frame& f : {Frame::enu({39.13, 27.58, 250.5}), Frame::ecef(), Frame::wgs84(), Frame::utm(35, true),
                         Frame::utm(60, false), Frame::unknown()})
    EXPECT_EQ(Frame::parse(f.to_string()), f) << f.to_string();
  EXPECT_EQ(Frame::parse("EPSG:32635"), Frame::utm(35, true));
  EXPECT_EQ(Frame::parse("epsg:32733"), Frame::utm(33, false));
  EXPECT_EQ(Frame::parse("UTM 35 N"), Frame::utm(35, true));
  EXPECT_EQ(Frame::parse("EPSG:4978"), Frame::ecef());
  EXPECT_EQ(Frame::utm(35, true).epsg(), 32635);
  EXPECT_EQ(Frame::utm(35, false).epsg(), 32735);
  EXPECT_THROW(Frame::parse("UTM61N"), std::invalid_argument);
  EXPECT_THROW(Frame::parse("ENU(91,0,0)"), std::invalid_argument);
  EXPECT_THROW(Frame::parse("ENU(1,2)"), std::invalid_argument);
  EXPECT_THROW(Frame::parse("ENU(a,2,3)"), std::invalid_argument);
  EXPECT_THROW(Frame::parse("Lambert93"), std::invalid_argument);
}

// A mine's own grid, named and unanchored: printed and parsed with its name as written, equal only
// to the same name, identity to itself and no conversion to any other frame (the message says
// why); a name that could not stand in a CSV comment or a WKT string is refused.
TEST(FrameLocal, NamedGridWithoutAnAnchor) {
  const Frame f = Frame::local("Mine Grid 2019");
  EXPECT_EQ(f.kind(), FrameKind::Local);
  EXPECT_EQ(f.to_string(), "LOCAL(Mine Grid 2019)");
  EXPECT_EQ(Frame::parse("  local( Mine Grid 2019 ) "), f);
  EXPECT_EQ(Frame::parse(f.to_string()), f);
  EXPECT_FALSE(Frame::parse("LOCAL(mine grid 2019)") == f) << "names are compared as written";
  EXPECT_EQ(Frame::parse("local"), Frame::unknown()) << "a bare 'local' names no grid: unknown, as before";
  EXPECT_TRUE(f.is_named());
  EXPECT_FALSE(f.is_georeferenced());
  EXPECT_EQ(f.epsg(), 0);
  const Eigen::Vector3d p(1234.5, -987.25, 310.0);
  EXPECT_EQ(FrameConverter(f, Frame::local("Mine Grid 2019"))(p), p);
  for (const Frame& other : {Frame::local("Plant grid"), Frame::enu({47.5, 19.04, 110}), Frame::utm(34, true), Frame::unknown()}) {
    try {
      FrameConverter c(f, other);
      ADD_FAILURE() << "converted to " << other.to_string();
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), ::testing::HasSubstr(other.kind() == FrameKind::Unknown ? "cannot convert" : "no geodetic anchor")) << other.to_string();
    }
  }
  for (const char* bad : {"LOCAL()", "LOCAL(a,b)", "LOCAL(grid \"1\")", "LOCAL(x(1))"}) EXPECT_THROW(Frame::parse(bad), std::invalid_argument) << bad;
  EXPECT_THROW(Frame::local(std::string(65, 'g')), std::invalid_argument);
}

// Any other EPSG CRS goes through PROJ (core/src/proj_crs.cpp); each case below is checked
// against a computation that does not use PROJ.
constexpr double kPi = 3.14159265358979323846;

// WGS 84 / Pseudo-Mercator (EPSG:3857, IOGP 373-7-2 method 1024): x = a lambda, y = a ln tan(pi/4
// + phi/2) on the sphere of radius a = 6378137 m, same datum, so the height passes through.
TEST(FrameEpsg, PseudoMercatorMatchesItsClosedForm) {
  const FrameConverter to(Frame::wgs84(), Frame::parse("EPSG:3857")), back(Frame::parse("EPSG:3857"), Frame::wgs84());
  for (const Eigen::Vector3d& g : {Eigen::Vector3d(19.0402, 47.4979, 110.0), Eigen::Vector3d(-122.4194, 37.7749, -30.0),
                                  Eigen::Vector3d(151.2093, -33.8688, 58.0)}) {
    const double a = 6378137.0, lam = g.x() * kPi / 180, phi = g.y() * kPi / 180;
    const Eigen::Vector3d p = to(g);
    EXPECT_NEAR(p.x(), a * lam, 1e-3);
    EXPECT_NEAR(p.y(), a * std::log(std::tan(kPi / 4 + phi / 2)), 1e-3);
    EXPECT_NEAR(p.z(), g.z(), 1e-6);
    EXPECT_LT((back(p) - g).head<2>().norm(), 1e-10);
  }
}

// ETRS89 / UTM zone 34N (EPSG:25834) against pitlab's own UTM34N (GeographicLib): PROJ's ETRS89 to
// WGS 84 is the null transformation (EPSG:1149), so the two transverse Mercator implementations
// (PROJ's Poder / Engsager series, GeographicLib's Krueger series) must agree to a millimetre.
TEST(FrameEpsg, Etrs89UtmAgreesWithGeographicLibUtm) {
  const FrameConverter c(Frame::parse("EPSG:25834"), Frame::utm(34, true));
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(500000, 5260000, 120), Eigen::Vector3d(260000, 5100000, 0), Eigen::Vector3d(760000, 7600000, 900)})
    EXPECT_LT((c(p) - p).norm(), 1e-3) << p.transpose();
  EXPECT_TRUE(Frame::parse("EPSG:4258").is_geographic());  // ETRS89 geographic: degrees
  EXPECT_FALSE(Frame::parse("EPSG:25834").is_geographic());
}

// OSGB36 / British National Grid (EPSG:27700) to WGS 84, by hand from the published definitions:
// the grid (transverse Mercator on the Airy 1830 ellipsoid, a = 6377563.396 m, 1/f = 299.3249646,
// origin 49 N 2 W, k0 = 0.9996012717, false easting 400 km, false northing -100 km) inverted with
// GeographicLib, Airy geocentric coordinates, then EPSG:1314 "OSGB36 to WGS 84 (6)" (position
// vector, EPSG method 9606: t = 446.448, -125.157, 542.06 m, r = 0.15, 0.247, 0.842", ds = -20.489
// ppm) and WGS 84 geodetic. The operation PROJ chose must be that one, and agree to a millimetre.
TEST(FrameEpsg, BritishNationalGridThroughItsPublishedHelmert) {
  const Frame bng = Frame::parse("EPSG:27700");
  const FrameConverter c(bng, Frame::wgs84());
  const GeographicLib::TransverseMercator tm(6377563.396, 1 / 299.3249646, 0.9996012717);
  const GeographicLib::Geocentric airy(6377563.396, 1 / 299.3249646);
  double x0 = 0, y0 = 0;
  tm.Forward(-2.0, 49.0, -2.0, x0, y0);
  const double as = kPi / 180 / 3600;
  Eigen::Matrix3d r;
  r << 1, -0.842 * as, 0.247 * as, 0.842 * as, 1, -0.15 * as, -0.247 * as, 0.15 * as, 1;
  const Eigen::Vector3d t(446.448, -125.157, 542.06);
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(651409.903, 313177.270, 30.0), Eigen::Vector3d(326000, 673000, 250.0),
                                  Eigen::Vector3d(180000, 40000, 0.0)}) {
    double lat = 0, lon = 0;
    tm.Reverse(-2.0, p.x() - 400000.0, p.y() + 100000.0 + y0, lat, lon);
    Eigen::Vector3d x;
    airy.Forward(lat, lon, p.z(), x.x(), x.y(), x.z());
    const Eigen::Vector3d w = t + (1 - 20.489e-6) * (r * x);
    const Geodetic g = geodetic_from_ecef(w);
    const Eigen::Vector3d got = c(p);
    const double m_per_deg = 111320.0;
    EXPECT_NEAR(got.y(), g.lat_deg, 1e-3 / m_per_deg) << p.transpose();
    EXPECT_NEAR(got.x(), g.lon_deg, 1e-3 / m_per_deg / std::cos(g.lat_deg * kPi / 180)) << p.transpose();
    EXPECT_NEAR(got.z(), g.h_m, 1e-3) << p.transpose();
  }
  EXPECT_NE(bng.epsg_operation().find("OSGB36 to WGS 84 (6)"), std::string::npos) << bng.epsg_operation();
  EXPECT_EQ(bng.epsg_name(), "OSGB36 / British National Grid");
}

// Names, and files that carry the frame: a GeoTIFF's CRS and a LAS file's VLRs.
TEST(FrameEpsg, ParsedPrintedAndCarriedByFiles) {
  const Frame bng = Frame::parse("epsg:27700");
  EXPECT_EQ(bng.kind(), FrameKind::Epsg);
  EXPECT_EQ(bng.to_string(), "EPSG:27700");
  EXPECT_EQ(bng.epsg(), 27700);
  EXPECT_EQ(Frame::parse(bng.to_string()), bng);
  EXPECT_FALSE(bng == Frame::parse("EPSG:2056"));
  EXPECT_EQ(Frame::epsg(32633), Frame::utm(33, true));  // the codes pitlab converts itself
  EXPECT_EQ(Frame::epsg(4326), Frame::wgs84());
  EXPECT_THROW(Frame::parse("EPSG:5773"), std::invalid_argument);    // EGM96 height: vertical
  EXPECT_THROW(Frame::parse("EPSG:999999"), std::invalid_argument);  // no such CRS
  EXPECT_THROW(Frame::parse("EPSG:27700.5"), std::invalid_argument);
  EXPECT_THROW(Frame::parse("EPSG:"), std::invalid_argument);
  test::TempDir dir;
  Raster r = Raster::filled(4, 3, {651400, 313200, 2, -2}, bng, 1.5);
  write_geotiff(dir / "bng.tif", r);
  EXPECT_EQ(read_geotiff(dir / "bng.tif").frame, bng);
  PointCloud cloud;
  cloud.frame = bng;
  cloud.positions = {{651409.903, 313177.270, 30.0}, {651410.5, 313178.0, 31.0}};
  write_las(dir / "bng.las", cloud);
  const PointCloud back = read_las(dir / "bng.las");
  EXPECT_EQ(back.frame, bng);
  EXPECT_LT((back.positions[0] - cloud.positions[0]).norm(), 1e-4);
}

}  // namespace
}  // namespace pitlab
