#pragma once
// Simulator parameters (sim/params/polibot_sim.yaml: vehicle, materials, motor, sensors) and
// scenarios (sim/scenarios/*.yaml: terrain, start pose, suspension mode, scripted drive profile).
// Both are read with polibot::core::ParamReader: unknown keys, wrong types and out-of-range values
// throw ParamError naming the key. Paths inside a file are relative to that file's folder.
#include <cstdint>
#include <string>
#include <vector>

#include "polibot/core/params.hpp"
#include "polibot/sim/terrain.hpp"
#include "polibot/sim/vehicle.hpp"

namespace polibot::sim {

struct SensorNoise {
  double accel_noise_m_s2 = 0.03, accel_bias_m_s2 = 0.05;  // white-noise sigma, bias sigma
  double gyro_noise_rad_s = 0.002, gyro_bias_rad_s = 0.003;
  double current_noise_a = 0.05, current_bias_a = 0.05;
  double voltage_noise_v = 0.01;
  double force_noise_n = 1.0, force_bias_n = 2.0;
  double torque_noise_nm = 0.05, torque_bias_nm = 0.05;
  double pose_noise_m = 0.02, pose_yaw_noise_rad = 0.005;
  double imu_position_m[3] = {0.0, 0.0, -0.05};  // IMU in the vehicle frame (origin A)
};

struct SimParams {
  VehicleModelParams vehicle;
  MaterialProps materials[kMaterialCount];
  SensorNoise noise;
  double battery_voltage_v = 25.2;  // 6S LiPo, charged
  double battery_resistance_ohm = 0.03;
  double ambient_temperature_c = 20.0;
  double motor_thermal_resistance_k_w = 1.5;  // winding to ambient
  double motor_thermal_time_s = 600.0;
  double watchdog_timeout_s = 0.3;
  double sensor_rate_hz = 100.0;
  double pose_rate_hz = 50.0;
  double patch_rate_hz = 2.0;
  double patch_size_m = 40.0;
  // A full terrain patch every this many s of sim time, deltas in between; 0: full patches only.
  double patch_keyframe_s = 10.0;
  // Every patch a keyframe for this many s of sim time from the first: the onboard processes start
  // with the simulator but are ready a few sim seconds later (8x pace), and must not wait up to
  // patch_keyframe_s for their first patch.
  double patch_keyframe_startup_s = 10.0;
};

struct CommandProfile {
  bool scripted = false;
  std::vector<double> t_s, v_m_s, yaw_rate_rad_s;  // piecewise constant, from t_s[i]
  double end_s = 1e18;                             // no MOTOR_CMD after this time
  double period_s = 0.1;                           // MOTOR_CMD rate of the script (10 Hz)
  double accel_limit_m_s2 = 0.3;                   // ramp between set points (like a planner)
};

struct Scenario {
  std::string name;
  std::string source;  // file it came from
  uint64_t seed = 1;
  double duration_s = 20.0;
  double physics_dt_s = 0.001;
  bool locked = false;  // locked-suspension mode
  // `drive: sprocket_speed`: the sprockets turn at the scripted speed exactly (ramped at the
  // script's accel limit every physics step), whatever the load: the drive of the thesis's
  // multibody ride runs ("an imposed angular velocity to the sprocket", section 4.2.5.1). The
  // firmware still runs and reports, its duty is not applied. Default `motor`: the DC-motor model
  // driven by the firmware's speed loop (what the rover has).
  bool imposed_sprocket_speed = false;
  double settle_s = 1.0;  // at rest before the script starts; locking happens here
  Pose3 start;
  bool start_from_terrain = false;  // use the generated map's start pose (mars maps)
  std::string geometry_path;        // the scenario's geometry_file, else the world's
  double gravity_m_s2 = 0;          // g, from the world description
  std::string params_path;
  CommandProfile commands;
  std::string terrain_base;  // folder of the scenario file (the terrain mapping is re-read
                             // from `source` when the terrain is built)
  // `planner_params: FILE` (optional; "" when absent): the planner parameters (the site's prior
  // map, material map and goal) a stack running this scenario uses unless the user gives their
  // own. Resolved relative to the scenario file, must exist; absolute. The simulator itself does
  // nothing with it: the tools (make_stack.sh, polibot-closedloop, polibot-campaign) read it.
  std::string planner_params_path;
  // The `terrain:` dtm_file / material_file of a `type: dtm` terrain as the site's tools see them
  // (e.g. the demo monitor's --dtm / --materials): a relative path made absolute against the
  // scenario's folder, a "${POLIBOT_MAP_DIR}/..." path kept verbatim (the caller knows its map
  // folder). "" for other terrain types or when absent. The simulator loads the same paths
  // (terrain_file_path, with ${POLIBOT_MAP_DIR} expanded).
  std::string site_dtm_file, site_material_file;
};

SimParams load_sim_params(const std::string& path);
// world_path "" = world.yaml in the config folder (gravity and the default geometry file come
// from the stack's world description, shared with the onboard processes).
Scenario load_scenario(const std::string& path, const std::string& world_path = "");
// Default file locations inside the source tree.
std::string default_params_path();
std::string default_geometry_path();

}  // namespace polibot::sim
