#include "polibot/maps/dtm.hpp"

#include <gdal_priv.h>
#include <ogr_spatialref.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <memory>
#include <stdexcept>

namespace polibot::maps {
namespace {

constexpr float kNan = std::numeric_limits<float>::quiet_NaN();
constexpr double kNoDataOut = -32768.0;

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw std::runtime_error("DTM '" + path + "': " + what);
}

struct DatasetCloser {
  void operator()(GDALDataset* d) const { GDALClose(d); }
};
using DatasetPtr = std::unique_ptr<GDALDataset, DatasetCloser>;

DatasetPtr open_raster(const std::string& path) {
  GDALAllRegister();
  auto* ds = static_cast<GDALDataset*>(
      GDALOpenEx(path.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY, nullptr, nullptr, nullptr));
  if (!ds) {
    const std::string why = CPLGetLastErrorMsg();
    fail(path,
         "GDAL cannot open it: " +
             (why.empty() ? std::string("not a raster format GDAL knows, or unreadable") : why));
  }
  return DatasetPtr(ds);
}

std::string lower(std::string s) {
  for (auto& ch : s) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return s;
}

GDALDataset* create_geotiff(const std::string& path, int cols, int rows, GDALDataType type) {
  GDALAllRegister();
  GDALDriver* drv = GetGDALDriverManager()->GetDriverByName("GTiff");
  if (!drv) throw std::runtime_error("GDAL has no GTiff driver");
  char** opts = nullptr;
  opts = CSLSetNameValue(opts, "COMPRESS", "DEFLATE");
  GDALDataset* ds = drv->Create(path.c_str(), cols, rows, 1, type, opts);
  CSLDestroy(opts);
  if (!ds) fail(path, std::string("cannot create: ") + CPLGetLastErrorMsg());
  return ds;
}

void set_georef(GDALDataset* ds, const Dtm& dtm) {
  // North-up: GDAL's row 0 is the top (highest y) row.
  double gt[6] = {dtm.geo_x0, dtm.resolution_m, 0.0, dtm.geo_y0 + dtm.rows * dtm.resolution_m,
                  0.0,        -dtm.resolution_m};
  ds->SetGeoTransform(gt);
  if (!dtm.projection_wkt.empty()) ds->SetProjection(dtm.projection_wkt.c_str());
}

}  // namespace

int Dtm::col_of(double x_m) const { return static_cast<int>(std::floor(x_m / resolution_m)); }
int Dtm::row_of(double y_m) const { return static_cast<int>(std::floor(y_m / resolution_m)); }

void Dtm::resize(int rows_, int cols_, double resolution) {
  rows = rows_;
  cols = cols_;
  resolution_m = resolution;
  const size_t n = static_cast<size_t>(rows) * cols;
  height_m.assign(n, 0.0f);
  known.assign(n, 1);
  material.assign(n, kMaterialUnknown);
}

double vertical_unit_to_m(const std::string& unit_in) {
  const std::string u = lower(unit_in);
  if (u.empty() || u == "m" || u == "metre" || u == "meter" || u == "metres" || u == "meters")
    return 1.0;
  if (u == "ft" || u == "foot" || u == "feet" || u == "international foot") return 0.3048;
  if (u == "us-ft" || u == "us survey foot" || u == "ftus" || u == "us_survey_foot")
    return 1200.0 / 3937.0;
  if (u == "cm" || u == "centimetre" || u == "centimeter") return 0.01;
  if (u == "mm" || u == "millimetre" || u == "millimeter") return 0.001;
  if (u == "km" || u == "kilometre" || u == "kilometer") return 1000.0;
  throw std::runtime_error("unknown vertical unit '" + unit_in + "'");
}

namespace {

// The raster's size and the band: fails unless it can be a height map.
// GDAL reads a band block by block, and a pixel-interleaved file stores every band in each
// block, so the memory one RasterIO needs follows from the header alone. A malformed header
// (found by fuzz_dtm: a 324-byte TIFF claiming 32,769 bands of 65,284 x 1 blocks) would have GDAL
// allocate 8.6 GB for the first row; reject it before reading.
void check_block(GDALDataset& ds, GDALRasterBand& band, const std::string& path,
                 const DtmLoadOptions& options) {
  int bx = 0, by = 0;
  band.GetBlockSize(&bx, &by);
  const char* il = ds.GetMetadataItem("INTERLEAVE", "IMAGE_STRUCTURE");
  const int64_t bands = il && EQUAL(il, "PIXEL") ? ds.GetRasterCount() : 1;
  // In double: the product of four header fields can exceed int64.
  const double bytes = static_cast<double>(std::max(bx, 1)) * std::max(by, 1) * bands *
                       std::max(GDALGetDataTypeSizeBytes(band.GetRasterDataType()), 1);
  const int64_t limit = std::max(kMaxDtmBlockBytes, 8 * options.max_cells);
  if (bytes > static_cast<double>(limit))
    fail(path, "a storage block of " + std::to_string(bx) + "x" + std::to_string(by) + " x " +
                   std::to_string(bands) + " band(s) is " + std::to_string(bytes) +
                   " bytes, more than the limit " + std::to_string(limit));
}

GDALRasterBand* check_raster(GDALDataset& ds, const std::string& path,
                             const DtmLoadOptions& options, int* rows_out, int* cols_out) {
  const int cols = ds.GetRasterXSize();
  const int rows = ds.GetRasterYSize();
  if (cols < 3 || rows < 3) fail(path, "raster smaller than 3x3");
  if (static_cast<int64_t>(cols) * rows > options.max_cells)
    fail(path, std::to_string(cols) + "x" + std::to_string(rows) +
                   " cells is more than the limit " + std::to_string(options.max_cells));
  if (options.band < 1 || options.band > ds.GetRasterCount())
    fail(path, "band " + std::to_string(options.band) + " does not exist");
  GDALRasterBand* band = ds.GetRasterBand(options.band);
  check_block(ds, *band, path, options);
  if (GDALDataTypeIsComplex(band->GetRasterDataType()))
    fail(path, "complex-valued raster is not a height map");
  const GDALColorInterp ci = band->GetColorInterpretation();
  if (ci == GCI_PaletteIndex || ci == GCI_RedBand || ci == GCI_GreenBand || ci == GCI_BlueBand ||
      ci == GCI_AlphaBand)
    fail(path, "a colour image (RGB/palette/alpha bands) is not a height map");
  *rows_out = rows;
  *cols_out = cols;
  return band;
}

struct PixelGeometry {
  double dx_m = 0, dy_m = 0;
  bool north_up = true;
};

// Pixel size in metres from a north-up geotransform gt; the origin and CRS into dtm.
PixelGeometry georeferenced_pixels(GDALDataset& ds, const std::string& path, const double gt[6],
                                   int rows, Dtm& dtm) {
  PixelGeometry px;
  if (gt[2] != 0.0 || gt[4] != 0.0) fail(path, "rotated geotransform is not supported");
  px.north_up = gt[5] < 0;
  double unit_m = 1.0;
  const OGRSpatialReference* srs = ds.GetSpatialRef();
  if (srs && srs->IsGeographic()) {
    // Degrees -> metres on the CRS's own body (Mars CRSs carry the Mars radius).
    OGRErr err = OGRERR_NONE;
    const double radius = srs->GetSemiMajor(&err);
    const double lat_c = (gt[3] + gt[5] * rows * 0.5) * M_PI / 180.0;
    px.dx_m = std::fabs(gt[1]) * M_PI / 180.0 * radius * std::cos(lat_c);
    px.dy_m = std::fabs(gt[5]) * M_PI / 180.0 * radius;
  } else {
    if (srs && srs->IsProjected()) unit_m = srs->GetLinearUnits();
    px.dx_m = std::fabs(gt[1]) * unit_m;
    px.dy_m = std::fabs(gt[5]) * unit_m;
  }
  dtm.geo_x0 = gt[0];
  dtm.geo_y0 = px.north_up ? gt[3] + gt[5] * rows : gt[3];
  if (const char* wkt = ds.GetProjectionRef()) dtm.projection_wkt = wkt;
  return px;
}

// ---- horizontal: pixel size in metres ----
PixelGeometry horizontal(GDALDataset& ds, const std::string& path, const DtmLoadOptions& options,
                         int rows, Dtm& dtm) {
  double gt[6] = {0, 1, 0, 0, 0, 1};
  const bool georef = ds.GetGeoTransform(gt) == CE_None;
  PixelGeometry px;
  if (georef) {
    px = georeferenced_pixels(ds, path, gt, rows, dtm);
  } else {
    if (options.pixel_size_m <= 0) fail(path, "no georeferencing and no pixel_size_m given");
    px.dx_m = px.dy_m = options.pixel_size_m;
    px.north_up = true;  // image convention: first line is the top
  }
  const double dx_m = px.dx_m, dy_m = px.dy_m;
  if (!(dx_m >= kMinPixelM && dx_m <= kMaxPixelM))
    fail(path, "pixel size " + std::to_string(dx_m) + " m is outside [" +
                   std::to_string(kMinPixelM) + ", " + std::to_string(kMaxPixelM) + "] m");
  if (!(dx_m > 0) || std::fabs(dx_m - dy_m) > 0.01 * std::max(dx_m, dy_m))
    fail(path, "pixels are not square (" + std::to_string(dx_m) + " x " + std::to_string(dy_m) +
                   " m): reproject it first (gdalwarp -tr)");
  return px;
}

struct VerticalScale {
  double scale = 1.0, offset = 0.0, nodata = 0.0, unit_m = 0.0;
  int has_nodata = 0;
  bool is_png = false;
};

// ---- vertical: scale/offset, unit, nodata ----
VerticalScale vertical(GDALDataset& ds, GDALRasterBand* band, const std::string& path,
                       const DtmLoadOptions& options) {
  VerticalScale vs;
  int has_scale = 0, has_offset = 0;
  vs.scale = band->GetScale(&has_scale);
  vs.offset = band->GetOffset(&has_offset);
  if (!has_scale) vs.scale = 1.0;
  if (!has_offset) vs.offset = 0.0;
  vs.nodata = band->GetNoDataValue(&vs.has_nodata);
  const std::string driver = ds.GetDriver() ? ds.GetDriver()->GetDescription() : "";
  vs.is_png = driver == "PNG";
  const char* unit_c = band->GetUnitType();
  std::string unit = unit_c ? unit_c : "";
  if (unit.empty()) unit = options.default_vertical_unit;
  try {
    vs.unit_m = vertical_unit_to_m(unit);
  } catch (const std::exception& e) {
    fail(path, e.what());
  }
  return vs;
}

// The height in metres of raw value v, or NaN when it is missing or not a height.
double height_of(double v, const VerticalScale& vs, const DtmLoadOptions& options) {
  const bool missing = std::isnan(v) || (vs.has_nodata && v == vs.nodata) || v < -1e30 || v > 1e30;
  if (missing) return kNan;
  double h = (v * vs.scale + vs.offset) * vs.unit_m;
  if (vs.is_png) h = h * options.png_scale_m + options.png_offset_m;
  if (!std::isfinite(h) || std::fabs(h) > 1e6) return kNan;  // not a height on any planet
  return h;
}

// Raw file rows (fr) into DTM rows (r, south first); returns the number of known cells.
int64_t fill_heights(const std::vector<double>& raw, bool north_up, const VerticalScale& vs,
                     const DtmLoadOptions& options, Dtm& dtm) {
  const int rows = dtm.rows, cols = dtm.cols;
  int64_t n_known = 0;
  for (int fr = 0; fr < rows; ++fr) {
    const int r = north_up ? rows - 1 - fr : fr;
    for (int c = 0; c < cols; ++c) {
      const double h = height_of(raw[static_cast<size_t>(fr) * cols + c], vs, options);
      const size_t i = dtm.index(r, c);
      if (std::isnan(h)) {
        dtm.height_m[i] = kNan;
        dtm.known[i] = 0;
        continue;
      }
      dtm.height_m[i] = static_cast<float>(h);
      ++n_known;
    }
  }
  return n_known;
}

}  // namespace

Dtm load_dtm(const std::string& path, const DtmLoadOptions& options) {
  DatasetPtr ds = open_raster(path);
  int rows = 0, cols = 0;
  GDALRasterBand* band = check_raster(*ds, path, options, &rows, &cols);
  Dtm dtm;
  const PixelGeometry px = horizontal(*ds, path, options, rows, dtm);
  const VerticalScale vs = vertical(*ds, band, path, options);

  std::vector<double> raw(static_cast<size_t>(rows) * cols);
  if (band->RasterIO(GF_Read, 0, 0, cols, rows, raw.data(), cols, rows, GDT_Float64, 0, 0) !=
      CE_None)
    fail(path, std::string("read failed: ") + CPLGetLastErrorMsg());

  dtm.resize(rows, cols, px.dx_m);
  if (fill_heights(raw, px.north_up, vs, options, dtm) == 0)
    fail(path, "no cell has a known height (all nodata)");
  return dtm;
}

void save_dtm_geotiff(const Dtm& dtm, const std::string& path) {
  if (dtm.height_m.size() != static_cast<size_t>(dtm.rows) * dtm.cols)
    fail(path, "height_m size does not match rows*cols");
  DatasetPtr ds(create_geotiff(path, dtm.cols, dtm.rows, GDT_Float32));
  set_georef(ds.get(), dtm);
  GDALRasterBand* band = ds->GetRasterBand(1);
  band->SetNoDataValue(kNoDataOut);
  band->SetUnitType("m");
  std::vector<float> out(dtm.height_m.size());
  for (int r = 0; r < dtm.rows; ++r)
    for (int c = 0; c < dtm.cols; ++c) {
      const size_t i = dtm.index(r, c);
      const bool ok = dtm.known.empty() || dtm.known[i];
      out[static_cast<size_t>(dtm.rows - 1 - r) * dtm.cols + c] =
          ok ? dtm.height_m[i] : static_cast<float>(kNoDataOut);
    }
  if (band->RasterIO(GF_Write, 0, 0, dtm.cols, dtm.rows, out.data(), dtm.cols, dtm.rows,
                     GDT_Float32, 0, 0) != CE_None)
    fail(path, std::string("write failed: ") + CPLGetLastErrorMsg());
}

void save_material_map(const Dtm& dtm, const std::string& path) {
  if (dtm.material.size() != static_cast<size_t>(dtm.rows) * dtm.cols)
    fail(path, "material size does not match rows*cols");
  DatasetPtr ds(create_geotiff(path, dtm.cols, dtm.rows, GDT_Byte));
  set_georef(ds.get(), dtm);
  GDALRasterBand* band = ds->GetRasterBand(1);
  band->SetNoDataValue(255);
  band->SetDescription("material: 0 paved/bedrock, 1 gravel, 2 sand/regolith, 255 unknown");
  std::vector<uint8_t> out(dtm.material.size());
  for (int r = 0; r < dtm.rows; ++r)
    for (int c = 0; c < dtm.cols; ++c) {
      const int8_t m = dtm.material[dtm.index(r, c)];
      out[static_cast<size_t>(dtm.rows - 1 - r) * dtm.cols + c] =
          m < 0 ? 255 : static_cast<uint8_t>(m);
    }
  if (band->RasterIO(GF_Write, 0, 0, dtm.cols, dtm.rows, out.data(), dtm.cols, dtm.rows, GDT_Byte,
                     0, 0) != CE_None)
    fail(path, std::string("write failed: ") + CPLGetLastErrorMsg());
}

void load_material_map(Dtm& dtm, const std::string& path) {
  DatasetPtr ds = open_raster(path);
  if (ds->GetRasterXSize() != dtm.cols || ds->GetRasterYSize() != dtm.rows)
    fail(path, "material map is " + std::to_string(ds->GetRasterXSize()) + "x" +
                   std::to_string(ds->GetRasterYSize()) + ", DTM is " + std::to_string(dtm.cols) +
                   "x" + std::to_string(dtm.rows));
  if (ds->GetRasterCount() < 1) fail(path, "material map has no raster band");
  check_block(*ds, *ds->GetRasterBand(1), path, DtmLoadOptions{});
  if (GDALDataTypeIsComplex(ds->GetRasterBand(1)->GetRasterDataType()))
    fail(path, "complex-valued raster is not a material map");
  double gt[6] = {0, 1, 0, 0, 0, -1};
  const bool north_up = ds->GetGeoTransform(gt) != CE_None || gt[5] < 0;
  std::vector<uint8_t> raw(static_cast<size_t>(dtm.rows) * dtm.cols);
  if (ds->GetRasterBand(1)->RasterIO(GF_Read, 0, 0, dtm.cols, dtm.rows, raw.data(), dtm.cols,
                                     dtm.rows, GDT_Byte, 0, 0) != CE_None)
    fail(path, "read failed");
  dtm.material.assign(raw.size(), kMaterialUnknown);
  for (int fr = 0; fr < dtm.rows; ++fr) {
    const int r = north_up ? dtm.rows - 1 - fr : fr;
    for (int c = 0; c < dtm.cols; ++c) {
      const uint8_t v = raw[static_cast<size_t>(fr) * dtm.cols + c];
      dtm.material[dtm.index(r, c)] =
          v <= kMaterialSand ? static_cast<int8_t>(v) : kMaterialUnknown;
    }
  }
}

}  // namespace polibot::maps
