// Development probe (not installed): runs a scenario and prints the state every 0.5 s.
#include <cstdio>
#include <cstdlib>

#include "polibot/sim/simulation.hpp"

using namespace polibot::sim;

int main(int argc, char** argv) {
  Scenario sc = load_scenario(argv[1]);
  if (argc > 2) sc.duration_s = std::atof(argv[2]);
  if (argc > 3) sc.locked = std::atoi(argv[3]) != 0;
  SimParams P = load_sim_params(getenv("PARAMS") ? getenv("PARAMS") : default_params_path());
  if (getenv("SD")) P.vehicle.spring_damping_n_s_m = atof(getenv("SD"));
  if (getenv("CD"))
    for (auto& m : P.materials) m.damping_n_s_m = atof(getenv("CD"));
  if (getenv("KB")) P.vehicle.belt_stiffness_n_m = atof(getenv("KB"));
  if (getenv("IT")) P.vehicle.solver_iterations = atoi(getenv("IT"));
  if (getenv("DT")) sc.physics_dt_s = atof(getenv("DT"));
  Simulation s(sc, P);
  while (!s.done()) {
    s.step(nullptr, nullptr);
    if (s.now_us() % (getenv("EVERY") ? atoi(getenv("EVERY")) : 500000) == 0) {
      const Vehicle& v = s.vehicle();
      double a[3], rpy[3];
      v.hull_position(a);
      v.hull_rpy(rpy);
      const SideTruth& l = v.side(0);
      const SideTruth& r = v.side(1);
      if (getenv("CSV2")) {  // t, x, pitch, N3..N6, T1, T2, S1..S3, L1..L3 (mm), L_track (mm),
                             // traction
        std::printf(
            "%.3f %.4f %.2f %.0f %.0f %.0f %.0f %.0f %.0f %.0f %.0f %.0f %.1f %.1f %.1f %.2f "
            "%.0f\n",
            s.now_us() * 1e-6, a[0], rpy[1] * 57.3, l.normal_load_n[0], l.normal_load_n[1],
            l.normal_load_n[2], l.normal_load_n[3], l.tension_n[0], l.tension_n[1],
            l.spring_force_n[0], l.spring_force_n[1], l.spring_force_n[2],
            l.spring_length_m[0] * 1e3, l.spring_length_m[1] * 1e3, l.spring_length_m[2] * 1e3,
            l.track_length_m * 1e3, l.traction_n);
        continue;
      }
      if (getenv("CSV")) {  // t, x, z, pitch, vx, vz, wy, N3..N6, S1..S3, theta1..4 (left)
        std::printf(
            "%.3f %.4f %.4f %.2f %.4f %.4f %.3f %.0f %.0f %.0f %.0f %.0f %.0f %.0f %.2f %.2f %.2f "
            "%.2f\n",
            s.now_us() * 1e-6, a[0], a[2], rpy[1] * 57.3, s.ride().cog_vx_m_s, s.ride().cog_vz_m_s,
            s.ride().pitch_rate_rad_s, l.normal_load_n[0], l.normal_load_n[1], l.normal_load_n[2],
            l.normal_load_n[3], l.spring_force_n[0], l.spring_force_n[1], l.spring_force_n[2],
            l.joint_rad[0] * 57.3, l.joint_rad[1] * 57.3, l.joint_rad[2] * 57.3,
            l.joint_rad[3] * 57.3);
        continue;
      }
      std::printf(
          "t=%5.2f wy=%7.2f vz=%7.4f x=%.3f y=%.4f z=%.4f pitch=%5.2f yaw=%6.3f vx=%.4f "
          "duty=%.3f/%.3f w=%.2f/%.2f i=%.2f/%.2f T=%.0f/%.0f N=%.0f %.0f %.0f %.0f sink=%.4f "
          "slip=%.3f flt=%d L=%.5f S=%.0f %.0f %.0f\n",
          s.now_us() * 1e-6, s.ride().pitch_rate_rad_s * 57.3, s.ride().cog_vz_m_s, a[0], a[1],
          a[2], rpy[1] * 57.3, rpy[2] * 57.3, s.ride().cog_vx_m_s, s.motor_controller(0).duty(),
          s.motor_controller(1).duty(), l.sprocket_speed_rad_s, r.sprocket_speed_rad_s, l.current_a,
          r.current_a, l.tension_n[0], l.tension_n[1], l.normal_load_n[0], l.normal_load_n[1],
          l.normal_load_n[2], l.normal_load_n[3], l.sinkage_m, l.slip,
          s.motor_controller(0).faults(), l.track_length_m, l.spring_force_n[0],
          l.spring_force_n[1], l.spring_force_n[2]);
    }
  }
}
