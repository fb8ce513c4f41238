#include "polibot/planner/sinkage_model.hpp"

#include <cmath>
#include <stdexcept>

#include "polibot/suspension/sinkage.hpp"

namespace polibot::planner {
VehicleParams vehicle_params_from_world(const core::World& w) {
  VehicleParams v;
  v.mass_kg = w.vehicle.mass_kg;
  v.gravity_m_s2 = w.gravity_m_s2;
  v.cog_height_m = w.vehicle.cog_height_m;
  v.track_gauge_m = w.vehicle.track_gauge_m;
  v.track_width_m = w.vehicle.track_width_m;
  v.contact_length_m = w.vehicle.contact_length_m;
  v.sprocket_radius_m = w.vehicle.sprocket_radius_m;
  v.gearbox_ratio = w.vehicle.gearbox_ratio;
  return v;
}

std::array<BekkerParams, 3> soil_table_from_world(const core::World& w) {
  // WorldMaterial order = kMaterialPaved..Sand
  static_assert(core::kWorldMaterials == 3, "paved, gravel, sand");
  return w.soils;
}

BekkerSinkageModel::BekkerSinkageModel(const VehicleParams& v, const std::array<BekkerParams, 3>& m)
    : v_(v), mat_(m) {
  if (v.track_width_m <= 0 || v.contact_length_m <= 0 || v.track_gauge_m <= 0 || v.mass_kg <= 0)
    throw std::runtime_error("BekkerSinkageModel: vehicle dimensions must be > 0");
}

double BekkerSinkageModel::sinkage_m(double delta, double gamma, int material) const {
  const BekkerParams& b = this->material(material);
  if (b.rigid || b.k_c / v_.track_width_m + b.k_phi <= 0) return 0.0;
  // Eqs. 3.74-3.75 with r = 0, v̇y = 0: W = m (g cos γ / 2 ± h/B g sin γ); the heavier track sinks.
  const double g = v_.gravity_m_s2;
  const double w =
      v_.mass_kg * (0.5 * g * std::cos(gamma) * std::cos(delta) +
                    v_.cog_height_m / v_.track_gauge_m * g * std::fabs(std::sin(gamma)));
  const double p_kpa = w / (v_.track_width_m * v_.contact_length_m) / 1000.0;  // rigid track
  const double z = std::pow(p_kpa / (b.k_c / v_.track_width_m + b.k_phi), 1.0 / b.n);  // Eq. 3.76
  return std::isfinite(z) ? z : 0.0;
}

namespace {
class SuspensionSinkageModel final : public SinkageModel {
 public:
  SuspensionSinkageModel(const std::array<BekkerParams, 3>& materials, double gravity_m_s2,
                         const std::string& geometry_file)
      : service_(polibot::suspension::load_geometry(geometry_file), options(gravity_m_s2)) {
    for (int m = 0; m < 3; ++m) rigid_[m] = materials[m].rigid;
    soil_ = materials;
  }
  double sinkage_m(double long_slope_rad, double lat_slope_rad, int material) const override {
    const int m = conservative_material(material);
    if (rigid_[m]) return 0.0;
    const double z = service_.sinkage_m(long_slope_rad, lat_slope_rad, soil_[m]);
    return std::isfinite(z) && z > 0 ? z : 0.0;
  }

 private:
  static polibot::suspension::SinkageOptions options(double gravity_m_s2) {
    polibot::suspension::SinkageOptions o;
    o.gravity_m_s2 = gravity_m_s2;
    return o;
  }
  polibot::suspension::SinkageService service_;
  std::array<bool, 3> rigid_{};
  std::array<BekkerParams, 3> soil_{};  // = polibot::suspension::BekkerParams
};
}  // namespace
std::unique_ptr<SinkageModel> make_suspension_sinkage_model(
    const std::array<BekkerParams, 3>& materials, double gravity_m_s2,
    const std::string& geometry_file) {
  return std::make_unique<SuspensionSinkageModel>(materials, gravity_m_s2, geometry_file);
}

}  // namespace polibot::planner
