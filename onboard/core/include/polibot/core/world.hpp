#pragma once
// The world and vehicle description shared by every process of a stack (params/world.yaml):
// gravity, the suspension geometry file, the vehicle's stated dimensions and the soil table.
// load_world() validates every key (ParamReader: unknown, missing, wrong-typed or out-of-range
// keys throw ParamError naming the key) and resolves geometry_file (beside the world file, then
// in the data folder; see resources.hpp). Init-time only.
#include <array>
#include <string>

namespace polibot::core {

// Materials of the soil table, also the planner's material-map codes and terrain classes.
enum WorldMaterial : int { kWorldPaved = 0, kWorldGravel = 1, kWorldSand = 2, kWorldMaterials = 3 };

// Bekker pressure-sinkage parameters of a soil (Eq. 3.76, units of thesis section 4.3): the one type
// of the concept; planner::BekkerParams and suspension::BekkerParams name it too.
struct WorldSoil {
  double n = 1.0;      // Bekker sinkage exponent (> 0)
  double k_c = 0.0;    // cohesive modulus, kN/m^(n+1)
  double k_phi = 0.0;  // frictional modulus, kN/m^(n+2)
  bool rigid = false;  // no sinkage (paved / bedrock)
};

struct WorldVehicle {
  double mass_kg = 0;            // m
  double cog_height_m = 0;       // h, above ground
  double track_gauge_m = 0;      // B
  double track_width_m = 0;      // b
  double contact_length_m = 0;   // first to last road wheel
  double sprocket_radius_m = 0;  // R_N
  double gearbox_ratio = 0;      // τ
};

struct World {
  std::string source;         // the file it was read from
  double gravity_m_s2 = 0;    // g
  std::string geometry_file;  // absolute, exists
  WorldVehicle vehicle;
  std::array<WorldSoil, kWorldMaterials> soils{};  // indexed by WorldMaterial
};

// Throws ParamError / std::runtime_error with the file and key.
World load_world(const std::string& path);
// The default world file: find_config("world.yaml").
std::string default_world_path();

}  // namespace polibot::core
