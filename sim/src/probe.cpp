// Development probe (not installed): drives the bare vehicle model on flat ground.
#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "polibot/sim/vehicle.hpp"

using namespace polibot::sim;

int main(int argc, char** argv) {
  const double duty = argc > 1 ? std::atof(argv[1]) : 0.1;
  const char* type = argc > 2 ? argv[2] : "flat";
  const int locked = argc > 3 ? std::atoi(argv[3]) : 0;
  const int mat = argc > 4 ? std::atoi(argv[4]) : 0;
  VehicleGeometry g = load_vehicle_geometry(POLIBOT_SOURCE_DIR "/onboard/suspension/params/polibot_geometry.yaml");
  for (int i = 0; i < 6; ++i) std::printf("W%d %.4f %.4f r %.3f\n", i + 1, g.wheel[i].x, g.wheel[i].z, g.radius_m[i]);
  std::printf("D %.4f %.4f F %.4f %.4f E %.4f %.4f cog %.4f %.4f\n", g.hinge_d.x, g.hinge_d.z, g.hinge_f.x, g.hinge_f.z, g.hinge_e.x, g.hinge_e.z, g.cog.x, g.cog.z);
  MaterialProps mats[3];
  mats[0].roughness_rms_m = getenv("RR") ? atof(getenv("RR")) : 0.0003; mats[0].roughness_corr_m = 0.05;
  mats[1].modulus_n_m2 = 6e5; mats[1].mu_static = 0.75; mats[1].mu_dynamic = 0.6; mats[1].rolling_resistance = 0.06; mats[1].roughness_rms_m = 0.004;
  mats[2].modulus_n_m2 = 1.05e5; mats[2].mu_static = 0.6; mats[2].mu_dynamic = 0.5; mats[2].rolling_resistance = 0.1; mats[2].roughness_rms_m = 0.002; mats[2].roughness_corr_m = 0.08;
  std::string yaml = std::string("type: ") + type + "\nmaterial: " + std::to_string(mat) + "\nfeature_x_m: 3.0\n";
  polibot::core::ParamReader r = polibot::core::ParamReader::from_string(yaml, "probe");
  Terrain t = Terrain::from_params(r, mats, 1);
  r.finish();
  VehicleParams p;
  if (getenv("KB")) p.belt_stiffness_n_m = atof(getenv("KB"));
  if (getenv("PT")) p.belt_pretension_n = atof(getenv("PT"));
  if (getenv("S3")) p.spring_preload_n[2] = atof(getenv("S3"));
  if (getenv("S1")) p.spring_preload_n[0] = atof(getenv("S1"));
  if (getenv("S2")) p.spring_preload_n[1] = atof(getenv("S2"));
  Vehicle v(p, g, t, Pose3{1.0, 0.0, 0.0});
  double d[2] = {0, 0};
  auto t0 = std::chrono::steady_clock::now();
  const int steps = 20000;
  for (int i = 0; i < steps; ++i) {
    if (i == 2000) { d[0] = d[1] = duty; if (locked) v.lock_suspension(); }
    v.step(0.001, d, 24.0);
    if (i % 500 == 0) {
      double a[3], rpy[3], vel[3];
      v.hull_position(a); v.hull_rpy(rpy); v.hull_velocity(vel);
      const SideTruth& s = v.side(0);
      std::printf("t=%.2f A=(%.3f %.3f %.4f) pitch=%.2fdeg v=%.3f w=%.2f i=%.2f T=%.0f/%.0f L=%.4f N=%.0f %.0f %.0f %.0f th=%.1f %.1f %.1f %.1f S=%.0f %.0f %.0f sink=%.4f\n",
        v.sim_time_s(), a[0], a[1], a[2], rpy[1] * 57.2958, vel[0], s.sprocket_speed_rad_s, s.current_a, s.tension_n[0], s.tension_n[1], s.track_length_m,
        s.normal_load_n[0], s.normal_load_n[1], s.normal_load_n[2], s.normal_load_n[3],
        s.joint_rad[0] * 57.3, s.joint_rad[1] * 57.3, s.joint_rad[2] * 57.3, s.joint_rad[3] * 57.3, s.spring_force_n[0], s.spring_force_n[1], s.spring_force_n[2], s.sinkage_m);
    }
  }
  auto t1 = std::chrono::steady_clock::now();
  const double wall = std::chrono::duration<double>(t1 - t0).count();
  std::printf("RTF %.1f (%.1f us/step)\n", steps * 0.001 / wall, wall / steps * 1e6);
}
