// DTM loader (GDAL): the input as a raster file in GDAL's in-memory file system. Any format GDAL
// recognises is reached (GeoTIFF, PNG, ASCII grid, ...); the size limit is checked from the header.
#include <cpl_conv.h>
#include <cpl_vsi.h>
#include <gdal.h>

#include <stdexcept>

#include "polibot/maps/dtm.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static bool init = [] {
    CPLSetConfigOption("CPL_LOG", "/dev/null");
    CPLSetErrorHandler(CPLQuietErrorHandler);
    CPLSetConfigOption("GDAL_DISABLE_READDIR_ON_OPEN", "EMPTY_DIR");
    GDALAllRegister();
    return true;
  }();
  (void)init;
  const char* path = "/vsimem/fuzz_dtm";
  VSILFILE* f = VSIFileFromMemBuffer(path, const_cast<GByte*>(data), size, FALSE);
  if (!f) return 0;
  VSIFCloseL(f);
  polibot::maps::DtmLoadOptions o;
  o.max_cells = 1 << 20;  // the fuzzer's memory limit; the default is checked by the unit tests
  try {
    const polibot::maps::Dtm d = polibot::maps::load_dtm(path, o);
    if (d.height_m.size() != static_cast<size_t>(d.rows) * d.cols) __builtin_trap();
  } catch (const std::runtime_error&) {
  }
  VSIUnlink(path);
  return 0;
}
