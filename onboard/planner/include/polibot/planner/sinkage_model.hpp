#pragma once
// Sinkage for cost c4 (Eq. 3.61), behind a small interface. The planner uses
// make_suspension_sinkage_model(): the suspension module's SinkageService (Eqs. 3.72-3.76 with the
// quasi-static model's wheel loads). BekkerSinkageModel is the simple reference it is cross-checked
// against in the tests: rigid track, uniform pressure, load transfer of Eqs. 3.74-3.75 at steady
// straight driving, Bekker's equation 3.76 on the heavier track.
#include <array>
#include <memory>
#include <string>

#include "polibot/core/world.hpp"

namespace polibot::planner {

class SinkageModel {
 public:
  virtual ~SinkageModel() = default;
  // long/lat slope angles δ, γ (Eqs. 3.72-3.73), rad; material kMaterial* (-1 unknown). Returns
  // sinkage >= 0, m. Must not allocate (used in the local cycle).
  virtual double sinkage_m(double long_slope_rad, double lat_slope_rad, int material) const = 0;
};

// Index into a [paved, gravel, sand] table: unknown or out-of-range materials count as sand, the
// softest class (the conservative choice for cost c4).
inline int conservative_material(int material) {
  return (material >= 0 && material <= 2) ? material : 2;
}

using BekkerParams = core::WorldSoil;  // the world's soil table entry (one type per concept)

struct VehicleParams {
  double mass_kg = 0;            // m
  double gravity_m_s2 = 0;       // g
  double cog_height_m = 0;       // h, above ground
  double track_gauge_m = 0;      // B, distance between the tracks
  double track_width_m = 0;      // b, contact width
  double contact_length_m = 0;   // first to last road wheel
  double sprocket_radius_m = 0;  // R
  double gearbox_ratio = 0;      // τ, motor speed / sprocket speed
};

// The vehicle numbers (with g) and the [paved, gravel, sand] soil table of the stack's world
// description (params/world.yaml, validated by core::load_world).
VehicleParams vehicle_params_from_world(const core::World& world);
std::array<BekkerParams, 3> soil_table_from_world(const core::World& world);

class BekkerSinkageModel final : public SinkageModel {
 public:
  // materials[0..2] = paved, gravel, sand.
  BekkerSinkageModel(const VehicleParams& v, const std::array<BekkerParams, 3>& materials);
  double sinkage_m(double long_slope_rad, double lat_slope_rad, int material) const override;
  const BekkerParams& material(int m) const { return mat_[conservative_material(m)]; }

 private:
  VehicleParams v_;
  std::array<BekkerParams, 3> mat_;
};

// The suspension-model sinkage service of polibot_sinkage (wheel loads from the quasi-static
// model, sinusoidal pressure, Eq. 3.76) with the planner's soil table materials[0..2] = paved,
// gravel, sand (rigid entries sink 0), gravity g (m/s^2) and the suspension geometry file (the
// world's). Throws std::runtime_error if the suspension model cannot build its table (bad
// geometry file, invalid gravity).
std::unique_ptr<SinkageModel> make_suspension_sinkage_model(
    const std::array<BekkerParams, 3>& materials, double gravity_m_s2,
    const std::string& geometry_file);

}  // namespace polibot::planner
