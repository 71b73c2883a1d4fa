// GeoTIFF rasters: round trips, CRS tags checked through GDAL/PROJ (an implementation independent of
// GeographicLib), and rasters without a CRS.
#include <gdal_priv.h>
#include <ogr_spatialref.h>

#include <cmath>

#include "pitlab/core/frame.hpp"
#include "pitlab/core/raster_io.hpp"
#include "test_util.hpp"

namespace pitlab {
namespace {
using test::TempDir;

Raster sample_raster(const Frame& frame) {
  Raster r = Raster::filled(7, 5, {500000.0, 4330050.0, 0.5, -0.5}, frame);
  for (int row = 0; row < r.height; ++row)
    for (int col = 0; col < r.width; ++col) r.at(col, row) = 200.0 + 0.1 * col - 0.01 * row + 1e-9 * col * row;
  r.at(3, 2) = std::nan("");
  return r;
}

TEST(GeoTiff, RoundTripUtm) {
  TempDir dir;
  const Raster r = sample_raster(Frame::utm(35, true));
  write_geotiff(dir / "dsm.tif", r);
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"dsm.tif"});
  const Raster back = read_geotiff(dir / "dsm.tif");
  EXPECT_EQ(back.width, 7);
  EXPECT_EQ(back.height, 5);
  EXPECT_EQ(back.frame, r.frame);
  EXPECT_EQ(back.transform.origin_x, 500000.0);
  EXPECT_EQ(back.transform.cell_height, -0.5);
  EXPECT_TRUE(std::isnan(back.at(3, 2)));
  EXPECT_EQ(back.valid_count(), 34u);
  for (std::size_t i = 0; i < r.values.size(); ++i)
    if (!std::isnan(r.values[i])) {
      EXPECT_EQ(back.values[i], r.values[i]);  // Float64, lossless DEFLATE
    }
}

TEST(GeoTiff, UtmCrsIsTheEpsgCode) {
  TempDir dir;
  write_geotiff(dir / "dsm.tif", sample_raster(Frame::utm(35, true)));
  GDALAllRegister();
  GDALDataset* ds = GDALDataset::Open((dir / "dsm.tif").c_str(), GDAL_OF_RASTER);
  ASSERT_NE(ds, nullptr);
  const OGRSpatialReference* srs = ds->GetSpatialRef();
  ASSERT_NE(srs, nullptr);
  EXPECT_STREQ(srs->GetAuthorityCode(nullptr), "32635");
  GDALClose(ds);
}

// The ENU raster CRS (PROJ's ellipsoidal orthographic projection at the anchor) must put a point of
// the ellipsoid at its ENU east/north: checked with PROJ against GeographicLib.
TEST(GeoTiff, EnuCrsAgreesWithEnuOnTheEllipsoid) {
  const Geodetic anchor{39.13, 27.58, 0.0};
  OGRSpatialReference target;
  ASSERT_EQ(target.importFromWkt(crs_wkt(Frame::enu(anchor)).c_str()), OGRERR_NONE);
  OGRSpatialReference wgs;
  wgs.importFromEPSG(4326);
  wgs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  target.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  OGRCoordinateTransformation* ct = OGRCreateCoordinateTransformation(&wgs, &target);
  ASSERT_NE(ct, nullptr);
  const LocalEnu enu(anchor);
  for (const auto& [dlat, dlon] : {std::pair{0.0, 0.0}, {0.005, 0.0}, {0.0, -0.01}, {-0.007, 0.008}}) {
    const Geodetic g{anchor.lat_deg + dlat, anchor.lon_deg + dlon, 0.0};
    double x = g.lon_deg, y = g.lat_deg;
    ASSERT_TRUE(ct->Transform(1, &x, &y));
    const Eigen::Vector3d e = enu.enu_from_geodetic(g);
    EXPECT_NEAR(x, e.x(), 1e-6);
    EXPECT_NEAR(y, e.y(), 1e-6);
  }
  OGRCoordinateTransformation::DestroyCT(ct);
}

TEST(GeoTiff, EnuFrameRoundTripsExactly) {
  TempDir dir;
  const Frame f = Frame::enu({39.13, 27.58, 251.5});
  write_geotiff(dir / "e.tif", sample_raster(f));
  EXPECT_EQ(read_geotiff(dir / "e.tif").frame, f);  // the height is kept via PITLAB_FRAME
}

// A local grid's raster carries an engineering CRS (LOCAL_CS, metres) that GDAL tools show, and
// reads back as the same frame: through pitlab's own tag, and through the CRS alone (as another
// tool's GeoTIFF, with a name holding characters a frame name cannot: kept as '_').
TEST(GeoTiff, LocalGridRoundTripsAsAnEngineeringCrs) {
  TempDir dir;
  const Frame f = Frame::local("Mine Grid 2019");
  write_geotiff(dir / "l.tif", sample_raster(f));
  EXPECT_EQ(read_geotiff(dir / "l.tif").frame, f);
  OGRSpatialReference srs;
  ASSERT_EQ(srs.SetLocalCS("Site (B) grid"), OGRERR_NONE);
  srs.SetLinearUnits(SRS_UL_METER, 1.0);
  char* wkt = nullptr;
  srs.exportToWkt(&wkt);
  EXPECT_EQ(frame_of_wkt(wkt), Frame::local("Site _B_ grid"));
  CPLFree(wkt);
  EXPECT_THAT(crs_wkt(f), ::testing::HasSubstr("LOCAL_CS[\"Mine Grid 2019\""));
}

TEST(GeoTiff, MissingCrsIsAnError) {
  TempDir dir;
  GDALAllRegister();
  {
    GDALDataset* ds = GetGDALDriverManager()->GetDriverByName("GTiff")->Create((dir / "nocrs.tif").c_str(), 4, 3, 1,
                                                                                  GDT_Float32, nullptr);
    double gt[6] = {0, 1, 0, 0, 0, -1};
    ds->SetGeoTransform(gt);
    GDALClose(ds);
  }
  PITLAB_EXPECT_INPUT_ERROR(read_geotiff(dir / "nocrs.tif"), "nocrs.tif", "no CRS");
  RasterReadOptions o;
  o.allow_missing_crs = true;
  EXPECT_FALSE(read_geotiff(dir / "nocrs.tif", o).frame.is_georeferenced());
  PITLAB_EXPECT_INPUT_ERROR(read_geotiff(dir / "none.tif"), "none.tif", "no such file");
  test::write_file(dir / "junk.tif", "not a tiff");
  PITLAB_EXPECT_INPUT_ERROR(read_geotiff(dir / "junk.tif"), "junk.tif", "not a readable raster");
}

TEST(GeoTiff, EcefRasterRefused) {
  TempDir dir;
  EXPECT_THROW(write_geotiff(dir / "x.tif", sample_raster(Frame::ecef())), Error);
  EXPECT_TRUE(dir.entries().empty());
}

}  // namespace
}  // namespace pitlab

namespace pitlab {
namespace {
// A north-up raster of 2 m cells whose top-left corner is (100, 50): the point (103.9, 47.9) lies
// in column 1, row 1 (x 102-104, y 46-48); the grid's edges belong to the cells right and below
// of them, as GDAL's pixel-is-area convention has it; outside the grid is NaN.
TEST(Raster, ValueAtIsTheCellHoldingThePoint) {
  Raster r = Raster::filled(3, 2, GeoTransform{100, 50, 2, -2}, Frame{}, 0.0);
  for (int row = 0; row < 2; ++row)
    for (int col = 0; col < 3; ++col) r.at(col, row) = 10 * row + col;
  EXPECT_EQ(r.value_at({103.9, 47.9}), 11);
  EXPECT_EQ(r.value_at({100.0, 50.0}), 0);
  EXPECT_EQ(r.value_at({102.0, 48.0}), 11);
  EXPECT_EQ(r.value_at({105.99, 46.01}), 12);
  for (const Eigen::Vector2d& p : {Eigen::Vector2d(99.99, 49), Eigen::Vector2d(106, 49), Eigen::Vector2d(101, 50.01), Eigen::Vector2d(101, 46)})
    EXPECT_TRUE(std::isnan(r.value_at(p))) << p.transpose();
}
}  // namespace
}  // namespace pitlab
