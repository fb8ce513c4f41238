// DTM loading through GDAL: pixel size, vertical unit, nodata, orientation, PNG scale, round trip.
#include <gdal_priv.h>
#include <gtest/gtest.h>
#include <ogr_spatialref.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "polibot/maps/dtm.hpp"

namespace maps = polibot::maps;

namespace {

std::string tmp_path(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("polibot_planner_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

// A north-up GeoTIFF written with GDAL itself: value(fr, c) = 10*fr + c in file row order.
void write_tiff(const std::string& path, int cols, int rows, double pixel, const char* unit,
                bool with_nodata, double nodata, const std::vector<float>& file_rows,
                bool projected_feet = false) {
  GDALAllRegister();
  GDALDriver* drv = GetGDALDriverManager()->GetDriverByName("GTiff");
  GDALDataset* ds = drv->Create(path.c_str(), cols, rows, 1, GDT_Float32, nullptr);
  ASSERT_NE(ds, nullptr);
  double gt[6] = {1000.0, pixel, 0, 5000.0, 0, -pixel};
  ds->SetGeoTransform(gt);
  if (projected_feet) {
    OGRSpatialReference srs;
    srs.importFromEPSG(2227);  // NAD83 / California zone 3 (ftUS): horizontal unit US survey foot
    char* wkt = nullptr;
    srs.exportToWkt(&wkt);
    ds->SetProjection(wkt);
    CPLFree(wkt);
  }
  GDALRasterBand* b = ds->GetRasterBand(1);
  if (unit) b->SetUnitType(unit);
  if (with_nodata) b->SetNoDataValue(nodata);
  std::vector<float> data = file_rows;
  ASSERT_EQ(b->RasterIO(GF_Write, 0, 0, cols, rows, data.data(), cols, rows, GDT_Float32, 0, 0),
            CE_None);
  GDALClose(ds);
}

std::vector<float> ramp(int cols, int rows) {
  std::vector<float> v(static_cast<size_t>(cols) * rows);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      v[static_cast<size_t>(r) * cols + c] = static_cast<float>(10 * r + c);
  return v;
}

}  // namespace

TEST(Dtm, GeoTiffInMetresKeepsPixelSizeAndFlipsRows) {
  const std::string p = tmp_path("m.tif");
  write_tiff(p, 5, 4, 0.5, "m", false, 0, ramp(5, 4));
  const maps::Dtm d = maps::load_dtm(p);
  EXPECT_EQ(d.cols, 5);
  EXPECT_EQ(d.rows, 4);
  EXPECT_DOUBLE_EQ(d.resolution_m, 0.5);
  // DTM row 0 is the lowest y = the last file row.
  EXPECT_FLOAT_EQ(d.height_m[d.index(0, 0)], 30.f);
  EXPECT_FLOAT_EQ(d.height_m[d.index(3, 4)], 4.f);
  EXPECT_DOUBLE_EQ(d.geo_y0, 5000.0 - 4 * 0.5);
}

TEST(Dtm, VerticalUnitFeetIsConvertedToMetres) {
  const std::string p = tmp_path("ft.tif");
  write_tiff(p, 4, 4, 1.0, "ft", false, 0, ramp(4, 4));
  const maps::Dtm d = maps::load_dtm(p);
  EXPECT_NEAR(d.height_m[d.index(0, 1)], 31 * 0.3048, 1e-4);
  EXPECT_NEAR(d.height_m[d.index(3, 3)], 3 * 0.3048, 1e-5);
}

TEST(Dtm, ProjectedFeetPixelSizeIsConvertedToMetres) {
  const std::string p = tmp_path("ftus.tif");
  write_tiff(p, 4, 4, 10.0, "m", false, 0, ramp(4, 4), true);
  const maps::Dtm d = maps::load_dtm(p);
  EXPECT_NEAR(d.resolution_m, 10.0 * 1200.0 / 3937.0, 1e-9);
}

TEST(Dtm, UnknownVerticalUnitIsAnError) {
  const std::string p = tmp_path("fathom.tif");
  write_tiff(p, 4, 4, 1.0, "fathom", false, 0, ramp(4, 4));
  EXPECT_THROW(maps::load_dtm(p), std::runtime_error);
}

TEST(Dtm, NodataBecomesUnknownNotZero) {
  const std::string p = tmp_path("nodata.tif");
  auto v = ramp(4, 4);
  v[0] = -32767.f;  // file row 0 col 0 -> DTM row 3 col 0
  v[5] = std::nanf("");
  write_tiff(p, 4, 4, 1.0, "m", true, -32767.0, v);
  const maps::Dtm d = maps::load_dtm(p);
  EXPECT_EQ(d.known[d.index(3, 0)], 0);
  EXPECT_TRUE(std::isnan(d.height_m[d.index(3, 0)]));
  EXPECT_EQ(d.known[d.index(2, 1)], 0);
  EXPECT_EQ(d.known[d.index(3, 1)], 1);
  int unknown = 0;
  for (auto k : d.known) unknown += k == 0;
  EXPECT_EQ(unknown, 2);
}

TEST(Dtm, MissingFileNamesThePath) {
  try {
    maps::load_dtm("/nonexistent/x.tif");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/x.tif"), std::string::npos);
  }
}

TEST(Dtm, SixteenBitPngUsesScaleAndPixelSize) {
  GDALAllRegister();
  const std::string p = tmp_path("h.png");
  GDALDriver* mem = GetGDALDriverManager()->GetDriverByName("MEM");
  GDALDataset* src = mem->Create("", 3, 3, 1, GDT_UInt16, nullptr);
  std::vector<uint16_t> v = {100, 200, 300, 400, 500, 600, 700, 800, 900};
  ASSERT_EQ(src->GetRasterBand(1)->RasterIO(GF_Write, 0, 0, 3, 3, v.data(), 3, 3, GDT_UInt16, 0, 0),
            CE_None);
  GDALDataset* png = GetGDALDriverManager()->GetDriverByName("PNG")->CreateCopy(
      p.c_str(), src, FALSE, nullptr, nullptr, nullptr);
  ASSERT_NE(png, nullptr);
  GDALClose(png);
  GDALClose(src);
  std::filesystem::remove(p + ".aux.xml");
  maps::DtmLoadOptions o;
  o.pixel_size_m = 0.2;
  o.png_scale_m = 0.01;
  o.png_offset_m = -1.0;
  const maps::Dtm d = maps::load_dtm(p, o);
  EXPECT_DOUBLE_EQ(d.resolution_m, 0.2);
  EXPECT_NEAR(d.height_m[d.index(2, 0)], 100 * 0.01 - 1.0, 1e-6);  // first PNG line is the top
  EXPECT_NEAR(d.height_m[d.index(0, 2)], 900 * 0.01 - 1.0, 1e-6);
}

TEST(Dtm, GeoTiffAndMaterialRoundTrip) {
  maps::Dtm d;
  d.resize(6, 7, 0.25);
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 7; ++c) {
      d.height_m[d.index(r, c)] = 0.1f * r - 0.05f * c;
      d.material[d.index(r, c)] = static_cast<int8_t>((r + c) % 4 - 1);
    }
  d.known[d.index(2, 3)] = 0;
  d.height_m[d.index(2, 3)] = std::nanf("");
  const std::string p = tmp_path("rt.tif"), pm = tmp_path("rt_mat.tif");
  maps::save_dtm_geotiff(d, p);
  maps::save_material_map(d, pm);
  maps::Dtm e = maps::load_dtm(p);
  maps::load_material_map(e, pm);
  ASSERT_EQ(e.rows, 6);
  ASSERT_EQ(e.cols, 7);
  EXPECT_DOUBLE_EQ(e.resolution_m, 0.25);
  for (size_t i = 0; i < d.height_m.size(); ++i) {
    EXPECT_EQ(e.known[i], d.known[i]);
    if (d.known[i]) {
      EXPECT_FLOAT_EQ(e.height_m[i], d.height_m[i]);
    }
    EXPECT_EQ(e.material[i], d.material[i]);
  }
}

TEST(Dtm, MaterialMapOfWrongSizeIsAnError) {
  maps::Dtm d;
  d.resize(4, 4, 1.0);
  d.material.assign(16, 0);
  const std::string pm = tmp_path("m4.tif");
  maps::save_material_map(d, pm);
  maps::Dtm e;
  e.resize(5, 4, 1.0);
  EXPECT_THROW(maps::load_material_map(e, pm), std::runtime_error);
}
