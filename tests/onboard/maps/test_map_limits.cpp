// Issue 16: map loaders check sizes from the header before allocating, and reject what is not a
// height map, with a reason.
#include <gdal_priv.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "polibot/maps/dtm.hpp"
#include "polibot/maps/movingai.hpp"

namespace maps = polibot::maps;

namespace {
std::string tmp(const std::string& name) {
  return ::testing::TempDir() + "pb_limits_" + std::to_string(getpid()) + "_" + name;
}
std::string write(const std::string& name, const std::string& text) {
  const std::string p = tmp(name);
  std::ofstream(p, std::ios::binary) << text;
  return p;
}
std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}
long max_rss_kb() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return ru.ru_maxrss;
}
// A GeoTIFF made with GDAL: cols x rows, `bands` bands of type t, pixel size px (m), sparse.
std::string geotiff(const std::string& name, int cols, int rows, int bands, GDALDataType t,
                    double px, const std::vector<float>& values = {}, double nodata = -9999) {
  GDALAllRegister();
  const std::string p = tmp(name);
  char** opt = CSLSetNameValue(nullptr, "SPARSE_OK", "TRUE");
  opt = CSLSetNameValue(opt, "TILED", "YES");
  GDALDataset* ds = GetGDALDriverManager()->GetDriverByName("GTiff")->Create(p.c_str(), cols, rows,
                                                                             bands, t, opt);
  CSLDestroy(opt);
  double gt[6] = {0, px, 0, rows * px, 0, -px};
  ds->SetGeoTransform(gt);
  ds->GetRasterBand(1)->SetNoDataValue(nodata);
  if (!values.empty()) {
    EXPECT_EQ(ds->GetRasterBand(1)->RasterIO(GF_Write, 0, 0, cols, rows,
                                             const_cast<float*>(values.data()), cols, rows,
                                             GDT_Float32, 0, 0),
              CE_None);
  }
  GDALClose(ds);
  return p;
}
}  // namespace

// Old code: a 52-byte header declaring 40000 x 40000 allocated 1.6 GB before failing.
TEST(MapLimits, HugeMovingAiHeaderFailsBeforeAllocating) {
  const std::string p = write("huge.map", "type octile\nheight 40000\nwidth 40000\nmap\n....\n");
  const long before = max_rss_kb();
  const std::string e = error_of([&] { maps::load_movingai_map(p); });
  EXPECT_NE(e.find("limit"), std::string::npos) << e;
  EXPECT_LT(max_rss_kb() - before, 100 * 1024) << "more than 100 MB taken";
  const std::string e2 = error_of([&] {
    maps::load_movingai_map(write("huger.map", "type octile\nheight 100000\nwidth 100000\nmap\n"));
  });
  EXPECT_NE(e2.find("bad height"), std::string::npos) << e2;
}

TEST(MapLimits, MovingAiHeaderAndRowsMustBeExact) {
  const std::string frac = write("frac.map", "type octile\nheight 2.5\nwidth 3\nmap\n...\n...\n");
  EXPECT_NE(error_of([&] { maps::load_movingai_map(frac); }).find("bad height"), std::string::npos);
  const std::string longrow = write("long.map", "type octile\nheight 2\nwidth 3\nmap\n....\n...\n");
  EXPECT_NE(error_of([&] { maps::load_movingai_map(longrow); }).find("width is 3"),
            std::string::npos);
}

TEST(MapLimits, ScenarioOutsideItsMapIsAnError) {
  const std::string p = write("out.scen", "version 1\n0\tm.map\t10\t10\t1\t1\t12\t3\t5.0\n");
  const std::string e = error_of([&] { maps::load_movingai_scen(p); });
  EXPECT_NE(e.find("outside"), std::string::npos) << e;
  EXPECT_NE(e.find("line 2"), std::string::npos) << e;
}

// Old code: a ~kB sparse 20000 x 20000 GeoTIFF took 3.4 GB at load.
TEST(MapLimits, HugeSparseGeoTiffFailsBeforeReading) {
  const std::string p = geotiff("huge.tif", 20000, 20000, 1, GDT_Float32, 1.0);
  const long before = max_rss_kb();
  const std::string e = error_of([&] { maps::load_dtm(p); });
  EXPECT_NE(e.find("limit"), std::string::npos) << e;
  EXPECT_LT(max_rss_kb() - before, 100 * 1024);
}

// fuzz_dtm found it (2026-12-24): a 324-byte TIFF whose header claims 32,769 pixel-interleaved
// bands of 65,284 x 1 blocks, so GDAL's first block read is an 8.6 GB allocation. It is rejected
// from the header, with the block in the message, before any of that memory is asked for.
TEST(MapLimits, PixelInterleavedBlockBeyondTheLimitFailsBeforeReading) {
  const std::string hex =
      "49492a00080000000e00000103000100000004ffff00010103000100000004000000020103000100000020000000"
      "0301"
      "03000100000001000000060103000100000001000000110104000100000004010000150103000100000001800000"
      "1601"
      "030001000000040000001701040001000000400000001c0103000100000001000000530103000100000002000000"
      "0e83"
      "0c0003000000bc00000082c40c0006000000d400000081a4020006000000b6000000000000002d30303030000000"
      "0000"
      "0000e03f000000000000e03f00000000000000000000000011010400010000000401000015010300010000000100"
      "0000"
      "1601030001000000040000001701040001000000400000001c010300010000000100000053010300010000000200"
      "0000"
      "0e830c0003000000bc00000082c40c00064e4f4441544100050000000600000007000000";
  std::string bytes;
  for (size_t i = 0; i + 1 < hex.size(); i += 2)
    bytes.push_back(static_cast<char>(std::stoi(hex.substr(i, 2), nullptr, 16)));
  ASSERT_EQ(bytes.size(), 324u);
  const std::string p = write("bands.tif", bytes);
  const long before = max_rss_kb();
  const std::string e = error_of([&] { maps::load_dtm(p); });
  EXPECT_NE(e.find("storage block"), std::string::npos) << e;
  EXPECT_NE(e.find("32769 band"), std::string::npos) << e;
  // The same file as the material layer of a DTM of its size (65,284 x 4) is rejected alike.
  maps::Dtm dtm;
  dtm.resize(4, 65284, 1.0);
  const std::string m = error_of([&] { maps::load_material_map(dtm, p); });
  EXPECT_NE(m.find("storage block"), std::string::npos) << m;
  EXPECT_LT(max_rss_kb() - before, 100 * 1024);
}

TEST(MapLimits, AllNodataDemIsAnErrorNotAStartInObstacle) {
  const std::string p =
      geotiff("nodata.tif", 8, 8, 1, GDT_Float32, 1.0, std::vector<float>(64, -9999.0f));
  EXPECT_NE(error_of([&] { maps::load_dtm(p); }).find("no cell has a known height"),
            std::string::npos);
}

TEST(MapLimits, AbsurdPixelSizeComplexAndRgbRastersAreRejected) {
  const std::vector<float> flat(64, 1.0f);
  const std::string big = geotiff("px.tif", 8, 8, 1, GDT_Float32, 1e300, flat);
  EXPECT_NE(error_of([&] { maps::load_dtm(big); }).find("pixel size"), std::string::npos);
  const std::string cplx = geotiff("cplx.tif", 8, 8, 1, GDT_CFloat32, 1.0);
  EXPECT_NE(error_of([&] { maps::load_dtm(cplx); }).find("complex"), std::string::npos);
  GDALAllRegister();
  const std::string rgb = tmp("rgb.tif");
  char** opt = CSLSetNameValue(nullptr, "PHOTOMETRIC", "RGB");
  GDALDataset* ds =
      GetGDALDriverManager()->GetDriverByName("GTiff")->Create(rgb.c_str(), 8, 8, 3, GDT_Byte, opt);
  CSLDestroy(opt);
  double gt[6] = {0, 1, 0, 8, 0, -1};
  ds->SetGeoTransform(gt);
  GDALClose(ds);
  EXPECT_NE(error_of([&] { maps::load_dtm(rgb); }).find("colour"), std::string::npos);
}

TEST(MapLimits, UnopenableFileHasAReason) {
  const std::string p = write("text.tif", "this is not a raster\n");
  const std::string e = error_of([&] { maps::load_dtm(p); });
  EXPECT_GT(e.size(), std::string("DTM '" + p + "': GDAL cannot open it: ").size()) << e;
}
