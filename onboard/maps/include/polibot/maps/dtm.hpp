#pragma once
// Terrain maps for the planner and the simulator (library polibot_maps).
//
// Map frame (thesis §3.3.1): metres, origin at the map's lower-left corner, x east (columns),
// y north (rows). Cell (row r, col c) covers [c*res, (c+1)*res) x [r*res, (r+1)*res); row 0 is the
// lowest y. Rasters on disk usually store the top row first; load_dtm flips them.
//
// Errors: every loader throws std::runtime_error naming the file and what is wrong (missing file,
// unsupported driver, non-square pixels, unknown vertical unit, dimension mismatch).
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace polibot::maps {

// Material classes of the material layer (the index of the planner's soil table,
// sinkage_model.hpp).
constexpr int8_t kMaterialUnknown = -1;
constexpr int8_t kMaterialPaved = 0;  // paved ground / bedrock
constexpr int8_t kMaterialGravel = 1;
constexpr int8_t kMaterialSand = 2;  // sand / regolith

// Largest map any loader or generator accepts (4096 x 4096 cells: ~0.3 GB while loading). The
// size is checked from the header, before anything is allocated.
constexpr int64_t kMaxDtmCells = int64_t{4096} * 4096;
// Floor of the largest storage block load_dtm lets GDAL read (bytes); see load_dtm.
constexpr int64_t kMaxDtmBlockBytes = int64_t{64} << 20;
// Pixel sizes a DTM may have (m).
constexpr double kMinPixelM = 1e-3, kMaxPixelM = 1e5;

struct Dtm {
  int rows = 0;
  int cols = 0;
  double resolution_m = 1.0;     // square cell size, m
  std::vector<float> height_m;   // rows*cols, row-major, row 0 = lowest y; NaN where !known
  std::vector<uint8_t> known;    // 1 = measured height, 0 = nodata (unknown, never zero height)
  std::vector<int8_t> material;  // kMaterial* per cell; kMaterialUnknown when not known
  // Georeferencing kept for writing back (CRS units of the lower-left corner; empty WKT if none).
  double geo_x0 = 0.0;
  double geo_y0 = 0.0;
  std::string projection_wkt;

  size_t index(int r, int c) const { return static_cast<size_t>(r) * cols + c; }
  bool in_bounds(int r, int c) const { return r >= 0 && c >= 0 && r < rows && c < cols; }
  double width_m() const { return cols * resolution_m; }
  double height_extent_m() const { return rows * resolution_m; }
  // Cell containing map point (x, y); may be out of bounds.
  int col_of(double x_m) const;
  int row_of(double y_m) const;
  // Centre of a cell in map coordinates.
  double x_of(int c) const { return (c + 0.5) * resolution_m; }
  double y_of(int r) const { return (r + 0.5) * resolution_m; }
  // Allocates rows*cols cells: height 0, known 1, material unknown.
  void resize(int rows_, int cols_, double resolution);
};

struct DtmLoadOptions {
  int band = 1;  // raster band holding heights
  // Rasters without georeferencing (e.g. PNG) have no pixel size: this one is used (m). <= 0 means
  // "must be georeferenced" and such a file is an error.
  double pixel_size_m = 1.0;
  // 16-bit PNG: height = value * png_scale_m + png_offset_m (after any scale/offset GDAL reports).
  double png_scale_m = 0.001;
  double png_offset_m = 0.0;
  // Vertical unit to assume when GDAL reports none ("" -> metres).
  std::string default_vertical_unit = "m";
  int64_t max_cells = kMaxDtmCells;  // larger rasters are rejected before reading
};

// Reads a DTM with GDAL (GeoTIFF, PDS .IMG, USGS DEM, PNG, anything GDAL opens). Honours the pixel
// size (projected CRS linear unit converted to metres; geographic CRS converted with the body
// radius of the CRS at the map centre), the band scale/offset, the vertical unit reported by
// GetUnitType() (m, cm, km, ft, US survey ft) and nodata (and NaN / < -1e30 fill values) ->
// unknown. Rejected (std::runtime_error naming the file and the reason): more than max_cells
// cells, a storage block GDAL would have to allocate that is larger than
// max(kMaxDtmBlockBytes, 8 x max_cells) bytes (a pixel-interleaved file's block holds every
// band: a header claiming 32,769 bands would make one row an 8.6 GB read), pixels outside
// [kMinPixelM, kMaxPixelM], complex or multi-band colour (RGB/palette) rasters, rasters with no
// known height at all.
Dtm load_dtm(const std::string& path, const DtmLoadOptions& options = {});

// Metres per unit for a vertical-unit string as GDAL reports it; throws for unknown units.
double vertical_unit_to_m(const std::string& unit);

// Writes heights as a Float32 GeoTIFF, unit "m", nodata -32768 for unknown cells, north-up.
void save_dtm_geotiff(const Dtm& dtm, const std::string& path);
// Writes the material layer as a Byte GeoTIFF (0 paved, 1 gravel, 2 sand; 255 = unknown, nodata).
void save_material_map(const Dtm& dtm, const std::string& path);
// Reads a material GeoTIFF written by save_material_map (or any 8-bit raster with those codes)
// into dtm.material; its size must equal the DTM's.
void load_material_map(Dtm& dtm, const std::string& path);

}  // namespace polibot::maps
