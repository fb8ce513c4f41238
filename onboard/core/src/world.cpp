#include "polibot/core/world.hpp"

#include <filesystem>

#include "polibot/core/params.hpp"
#include "polibot/core/resources.hpp"

namespace polibot::core {

namespace {
WorldSoil read_soil(ParamReader s) {
  WorldSoil soil;
  soil.rigid = s.get_bool("rigid", false);
  if (!soil.rigid) {
    soil.n = s.get_double("n", 0.1, 3.0);
    soil.k_c = s.get_double("k_c", 0.0, 1e6);
    soil.k_phi = s.get_double("k_phi", 0.0, 1e7);
  }
  s.finish();
  return soil;
}
}  // namespace

World load_world(const std::string& path) {
  ParamReader r = ParamReader::from_file(path);
  World w;
  w.source = path;
  w.gravity_m_s2 = r.get_double("gravity_m_s2", 0.1, 30.0);
  w.geometry_file =
      resolve_resource(r.get_string("geometry_file"),
                       std::filesystem::path(r.source_of("geometry_file")).parent_path().string(),
                       path + ": parameter '" + r.full_key("geometry_file") + "'");
  {
    ParamReader v = r.child("vehicle");
    w.vehicle.mass_kg = v.get_double("mass_kg", 1.0, 1e5);
    w.vehicle.cog_height_m = v.get_double("cog_height_m", 0.0, 10.0);
    w.vehicle.track_gauge_m = v.get_double("track_gauge_m", 0.01, 10.0);
    w.vehicle.track_width_m = v.get_double("track_width_m", 0.001, 5.0);
    w.vehicle.contact_length_m = v.get_double("contact_length_m", 0.01, 20.0);
    w.vehicle.sprocket_radius_m = v.get_double("sprocket_radius_m", 0.001, 5.0);
    w.vehicle.gearbox_ratio = v.get_double("gearbox_ratio", 0.01, 1e4);
    v.finish();
  }
  {
    ParamReader s = r.child("soils");
    w.soils[kWorldPaved] = read_soil(s.child("paved"));
    w.soils[kWorldGravel] = read_soil(s.child("gravel"));
    w.soils[kWorldSand] = read_soil(s.child("sand"));
    s.finish();
  }
  r.finish();
  return w;
}

std::string default_world_path() { return find_config("world.yaml"); }

}  // namespace polibot::core
