#include "polibot/sim/scenario.hpp"

#include <cmath>
#include <filesystem>

#include "polibot/core/resources.hpp"
#include "polibot/core/world.hpp"

namespace polibot::sim {

std::string default_params_path() { return core::find_config("polibot_sim.yaml"); }
std::string default_geometry_path() {
  return core::load_world(core::default_world_path()).geometry_file;
}

namespace {
// vehicle: (and its motor:) mapping.
void read_vehicle(core::ParamReader& r, VehicleModelParams& vp) {
  core::ParamReader v = r.child("vehicle");
  vp.total_mass_kg = v.get_double("total_mass_kg", 1, 1000);
  auto inertia = v.get_double_list("inertia_kg_m2", 0.01, 1000, 3);
  for (int i = 0; i < 3; ++i) vp.inertia_kg_m2[i] = inertia[i];
  auto arms = v.get_double_list("arm_mass_kg", 0.01, 100, 4);
  for (int i = 0; i < 4; ++i) vp.arm_mass_kg[i] = arms[i];
  vp.arm_gyration_m = v.get_double("arm_gyration_m", 0.001, 1.0);
  vp.spring_damping_n_s_m = v.get_double("spring_damping_n_s_m", 0, 1e5);
  auto pre = v.get_double_list("spring_preload_n", -1, 1e5, 3);
  for (int i = 0; i < 3; ++i) vp.spring_preload_n[i] = pre[i];
  vp.spring_min_length_fraction = v.get_double("spring_min_length_fraction", 0.05, 0.99);
  vp.max_arm_travel_rad = v.get_double("max_arm_travel_deg", 0.5, 90) * M_PI / 180.0;
  vp.belt_stiffness_n_m = v.get_double("belt_stiffness_n_m", 1e3, 1e9);
  vp.belt_pretension_n = v.get_double("belt_pretension_n", -1, 1e5);
  vp.belt_mass_kg = v.get_double("belt_mass_kg", 0, 100);
  vp.sprocket_radius_m = v.get_double("sprocket_radius_m", 0.01, 1.0);
  vp.span_modulus_max_n_m2 = v.get_double("span_modulus_max_n_m2", 0, 1e10);
  vp.span_taut_string = v.get_bool("span_taut_string", false);
  vp.locked_belt_fixed_loop = v.get_bool("locked_belt_fixed_loop", false);
  vp.contact_damping_time_s = v.get_double("contact_damping_time_s", 0.0, 1.0, 0.0);
  vp.belt_bridge_m = v.get_double("belt_bridge_m", 0, 1.0);
  vp.belt_envelope_slope = v.get_double("belt_envelope_slope", 0, 100.0);
  vp.belt_wrap_from_load = v.get_bool("belt_wrap_from_load", false);
  vp.belt_wrap_sides = v.get_double("belt_wrap_sides", 0.5, 4.0, 2.0);
  vp.belt_wrap_time_s = v.get_double("belt_wrap_time_s", 0.0, 1.0, 0.02);
  vp.bristle_stiffness_n_m = v.get_double("bristle_stiffness_n_m", 0, 1e7);
  vp.bristle_damping_n_s_m = v.get_double("bristle_damping_n_s_m", 0, 1e5);
  vp.bristle_friction_circle = v.get_bool("bristle_friction_circle", false);
  vp.wheel_samples = static_cast<int>(v.get_int("wheel_samples", 4, 64));
  vp.span_samples = static_cast<int>(v.get_int("span_samples", 2, 64));
  vp.solver_iterations = static_cast<int>(v.get_int("solver_iterations", 1, 500));
  vp.implicit_arms = v.get_bool("implicit_arms", false);
  vp.shoe_pitch_m = v.get_double("shoe_pitch_m", 0.0, 0.2, 0.0);
  vp.sprocket_teeth = static_cast<int>(v.get_int("sprocket_teeth", 3, 100, 17));
  vp.belt_base_thickness_m = v.get_double("belt_base_thickness_m", 0.0, 0.05, 0.008);
  core::ParamReader m = v.child("motor");
  MotorParams& mp = vp.motor;
  mp.kt_nm_a = m.get_double("kt_nm_a", 1e-4, 10);
  mp.ke_v_s_rad = m.get_double("ke_v_s_rad", 1e-4, 10);
  mp.resistance_ohm = m.get_double("resistance_ohm", 1e-3, 100);
  mp.gear_ratio = m.get_double("gear_ratio", 1, 1000);
  mp.efficiency = m.get_double("efficiency", 0.1, 1.0);
  mp.rotor_inertia_kg_m2 = m.get_double("rotor_inertia_kg_m2", 1e-7, 1);
  mp.coulomb_friction_nm = m.get_double("coulomb_friction_nm", 0, 10);
  mp.viscous_friction_nm_s = m.get_double("viscous_friction_nm_s", 0, 1);
  m.finish();
  v.finish();
}

// materials: paved, gravel, sand.
void read_materials(core::ParamReader& r, MaterialProps* materials) {
  core::ParamReader mats = r.child("materials");
  const char* names[kMaterialCount] = {"paved", "gravel", "sand"};
  for (int i = 0; i < kMaterialCount; ++i) {
    core::ParamReader m = mats.child(names[i]);
    MaterialProps& mp = materials[i];
    const double width = m.get_double("track_width_m", 0.01, 2.0);
    if (m.has("bekker_k_c_n_m2")) {
      // Bekker n = 1: p = (k_c / b + k_phi) z, force per metre of contact = b p.
      const double kc = m.get_double("bekker_k_c_n_m2", 0, 1e9);
      const double kphi = m.get_double("bekker_k_phi_n_m3", 0, 1e12);
      mp.modulus_n_m2 = kc + width * kphi;
    } else {
      mp.modulus_n_m2 = width * m.get_double("contact_pressure_modulus_n_m3", 1e3, 1e12);
    }
    mp.damping_n_s_m = m.get_double("damping_n_s_m", 0, 1e6);
    mp.mu_static = m.get_double("mu_static", 0, 3);
    mp.mu_dynamic = m.get_double("mu_dynamic", 0, 3);
    mp.v_stiction_m_s = m.get_double("v_stiction_m_s", 1e-4, 10);
    mp.v_friction_m_s = m.get_double("v_friction_m_s", 1e-4, 10);
    if (mp.v_friction_m_s <= mp.v_stiction_m_s)
      throw core::ParamError(m.full_key("v_friction_m_s") + ": must exceed v_stiction_m_s");
    mp.rolling_resistance = m.get_double("rolling_resistance", 0, 1);
    mp.roughness_rms_m = m.get_double("roughness_rms_m", 0, 0.1);
    mp.roughness_corr_m = m.get_double("roughness_corr_m", 1e-3, 10);
    m.finish();
  }
  mats.finish();
}

// The site's map files of a dtm terrain (Scenario::site_dtm_file). Reads without finish(): the
// terrain mapping is checked in full by Terrain::from_params.
void read_site_map_files(core::ParamReader t, Scenario& s) {
  if (!t.has("type") || t.get_string("type") != "dtm") return;
  s.site_dtm_file = terrain_file_path(t, "dtm_file");
  s.site_material_file = terrain_file_path(t, "material_file");
}

}  // namespace

SimParams load_sim_params(const std::string& path) {
  core::ParamReader r = core::ParamReader::from_file(path);
  SimParams p;
  read_vehicle(r, p.vehicle);
  read_materials(r, p.materials);
  {
    core::ParamReader s = r.child("sensors");
    SensorNoise& n = p.noise;
    n.accel_noise_m_s2 = s.get_double("accel_noise_m_s2", 0, 10);
    n.accel_bias_m_s2 = s.get_double("accel_bias_m_s2", 0, 10);
    n.gyro_noise_rad_s = s.get_double("gyro_noise_rad_s", 0, 10);
    n.gyro_bias_rad_s = s.get_double("gyro_bias_rad_s", 0, 10);
    n.current_noise_a = s.get_double("current_noise_a", 0, 100);
    n.current_bias_a = s.get_double("current_bias_a", 0, 100);
    n.voltage_noise_v = s.get_double("voltage_noise_v", 0, 10);
    n.force_noise_n = s.get_double("force_noise_n", 0, 1000);
    n.force_bias_n = s.get_double("force_bias_n", 0, 1000);
    n.torque_noise_nm = s.get_double("torque_noise_nm", 0, 100);
    n.torque_bias_nm = s.get_double("torque_bias_nm", 0, 100);
    n.pose_noise_m = s.get_double("pose_noise_m", 0, 100);
    n.pose_yaw_noise_rad = s.get_double("pose_yaw_noise_rad", 0, 10);
    auto imu = s.get_double_list("imu_position_m", -5, 5, 3);
    for (int i = 0; i < 3; ++i) n.imu_position_m[i] = imu[i];
    p.sensor_rate_hz = s.get_double("rate_hz", 1, 1000);
    s.finish();
  }
  p.battery_voltage_v = r.get_double("battery_voltage_v", 1, 100);
  p.battery_resistance_ohm = r.get_double("battery_resistance_ohm", 0, 10);
  p.ambient_temperature_c = r.get_double("ambient_temperature_c", -100, 100);
  p.motor_thermal_resistance_k_w = r.get_double("motor_thermal_resistance_k_w", 0, 100);
  p.motor_thermal_time_s = r.get_double("motor_thermal_time_s", 1, 1e5);
  p.watchdog_timeout_s = r.get_double("watchdog_timeout_s", 0.01, 10);
  p.pose_rate_hz = r.get_double("pose_rate_hz", 0.1, 1000);
  p.patch_rate_hz = r.get_double("patch_rate_hz", 0.01, 100);
  p.patch_size_m = r.get_double("patch_size_m", 1, 1000);
  p.patch_keyframe_s = r.get_double("patch_keyframe_s", 0, 3600, 5.0);  // optional: older files
  p.patch_keyframe_startup_s = r.get_double("patch_keyframe_startup_s", 0, 3600, 10.0);
  r.finish();
  return p;
}

Scenario load_scenario(const std::string& path, const std::string& world_path) {
  core::ParamReader r = core::ParamReader::from_file(path);
  const core::World world =
      core::load_world(world_path.empty() ? core::default_world_path() : world_path);
  Scenario s;
  s.gravity_m_s2 = world.gravity_m_s2;
  s.source = path;
  s.name = r.get_string("name");
  s.seed = static_cast<uint64_t>(r.get_int("seed", 0, INT64_MAX, 1));
  s.duration_s = r.get_double("duration_s", 0.01, 1e6);
  s.physics_dt_s = r.get_double("physics_dt_s", 1e-4, 0.005, 0.001);
  s.locked = r.get_enum("suspension", {"unlocked", "locked"}, "unlocked") == "locked";
  s.settle_s = r.get_double("settle_s", 0.0, 100.0, 1.0);
  s.imposed_sprocket_speed =
      r.get_enum("drive", {"motor", "sprocket_speed"}, "motor") == "sprocket_speed";
  s.geometry_path = r.has("geometry_file") ? r.get_path("geometry_file") : world.geometry_file;
  s.params_path = r.has("params_file") ? r.get_path("params_file") : default_params_path();
  {
    core::ParamReader st = r.child("start");
    s.start_from_terrain = st.get_bool("from_terrain", false);
    s.start.x = st.get_double("x_m", -1e6, 1e6, 0.0);
    s.start.y = st.get_double("y_m", -1e6, 1e6, 0.0);
    s.start.yaw = st.get_double("yaw_deg", -360, 360, 0.0) * M_PI / 180.0;
    st.finish();
  }
  if (r.has("commands")) {
    core::ParamReader c = r.child("commands");
    CommandProfile& cp = s.commands;
    cp.scripted = true;
    cp.t_s = c.get_double_list("t_s", 0, 1e6);
    const int n = static_cast<int>(cp.t_s.size());
    cp.v_m_s = c.get_double_list("v_m_s", -2, 2, n);
    cp.yaw_rate_rad_s = c.has("yaw_rate_rad_s") ? c.get_double_list("yaw_rate_rad_s", -5, 5, n)
                                                : std::vector<double>(n, 0.0);
    cp.end_s = c.get_double("end_s", 0, 1e18, 1e18);
    cp.period_s = c.get_double("period_s", 0.001, 10, 0.1);
    cp.accel_limit_m_s2 = c.get_double("accel_limit_m_s2", 0.01, 100, 0.3);
    for (int i = 1; i < n; ++i)
      if (cp.t_s[i] < cp.t_s[i - 1])
        throw core::ParamError(c.full_key("t_s") + ": must be non-decreasing");
    c.finish();
  }
  if (r.has("planner_params"))
    s.planner_params_path =
        std::filesystem::absolute(r.get_existing_path("planner_params")).lexically_normal();
  if (!r.has("terrain")) throw core::ParamError(path + ": terrain: required mapping");
  read_site_map_files(r.child("terrain"), s);  // Terrain::from_params checks all keys when built
  const auto slash = path.find_last_of('/');
  s.terrain_base = slash == std::string::npos ? "." : path.substr(0, slash);
  r.finish();
  return s;
}

}  // namespace polibot::sim
