#pragma once
// Polibot multibody model in Bullet (double precision): hull + per side the front swing arm FSA
// (hinge D, carries idler W2 and road wheel W3), the middle bogie BFA (hinge F on the hull, W4) and
// BRA (hinged to BFA at F, W5) with spring S1 between them, and the rear swing arm RSA (hinge E,
// W6). Springs S1..S3 follow Eq. 3.38 (rigid below preload = the arm rests on its full-extension
// stop, a hinge limit; linear k above it; viscous damper in parallel).
//
// Track formulation (equivalent, not discrete shoes; see vehicle.cpp for the justification):
//  - the belt is the convex envelope of W1..W6 in the side plane; its length L is computed each
//    step and the tension T = max(0, T_pre + k_belt (L - L_nom)) acts on every wrapped wheel as
//    T (u_out + u_in): this is what keeps the track length and loads FSA/RSA/bogie as in Eq. 3.36;
//  - ground contact acts on the belt where it wraps the wheels (arc contact) and on the straight
//    belt spans between wheels (span contact, bridging gaps and strips);
//  - friction is computed from the slip between belt surface speed r_s*omega_s and the ground;
//    its along-track sum is the sprocket load (tension difference T1 - T2), its reaction drives
//    the hull; the tight-side tension excess loads W6 (forward) or W2 (reverse);
//  - one belt/sprocket degree of freedom per side (motor rotor and belt inertia reflected).
// Terramechanics per contact (no Bullet collision shapes at all): wheel arcs use the nearest point
// of a world-anchored terrain polyline (Terrain::wheel_height: belt bridging + enveloping),
// pressure p = k z (Bekker, n = 1) integrated over the chord, Adams-style damping capped for
// explicit stability, regularised Coulomb friction (mu_s at v_stiction, mu_d beyond v_friction),
// rolling resistance per material.
// Lateral stiction: ground-anchored bristles per track half (friction has no force at zero slip).
//
// The model allocates at construction only; step() is allocation-free and deterministic
// (single-threaded Bullet world, fixed step, fixed creation order).
#include <cmath>
#include <memory>

#include "polibot/sim/terrain.hpp"
#include "polibot/sim/vehicle_geometry.hpp"

class btDiscreteDynamicsWorld;
class btRigidBody;
class btHingeConstraint;
class btCollisionShape;
class btDefaultCollisionConfiguration;
class btCollisionDispatcher;
class btBroadphaseInterface;
class btSequentialImpulseConstraintSolver;

namespace polibot::sim {

struct MotorParams {
  double kt_nm_a = 0.06;         // torque constant
  double ke_v_s_rad = 0.06;      // back-EMF constant
  double resistance_ohm = 0.25;  // armature + driver resistance
  double gear_ratio = 30.0;      // tau
  double efficiency = 0.85;      // gearbox
  double rotor_inertia_kg_m2 = 1.5e-4;
  double coulomb_friction_nm = 0.02;    // motor shaft
  double viscous_friction_nm_s = 2e-5;  // motor shaft
};

// The Bullet model's numbers (masses, springs, belt, contact sampling, solver, motors); the
// stated vehicle dimensions the onboard processes share are core::WorldVehicle (params/world.yaml).
// Defaults = params/polibot_sim.yaml (test SimParams.HeaderDefaultsEqualTheShippedYaml).
struct VehicleModelParams {
  double gravity_m_s2 = 9.81;   // g: set from the world description (Scenario::gravity_m_s2)
  double total_mass_kg = 97.0;  // section 4.2.4.1
  double inertia_kg_m2[3] = {8.1, 6.3, 10.1};    // Table 4.12, whole vehicle about its CoG
  double arm_mass_kg[4] = {2.5, 1.2, 1.2, 1.5};  // FSA (with W2, W3), BFA (W4), BRA (W5), RSA (W6)
  double arm_gyration_m = 0.06;
  double spring_damping_n_s_m = 800.0;               // 0.8 N s/mm, section 4.2.4.2
  double spring_preload_n[3] = {130.0, 0.0, 180.0};  // S1..S3 override; < 0: geometry file value
  double spring_min_length_fraction = 0.45;          // bump stop at this fraction of L_max
  double max_arm_travel_rad = 11.5 * M_PI / 180.0;   // stops around the calibration pose
  double belt_stiffness_n_m = 3e5;                   // steel-cord belt, E*A/L (Table 3.11 scale)
  // Tension at L_nom, calibrated to the static pose of Table 4.7 by
  // tools/sim_calibration/calibrate_pretension.sh (the value and its run: polibot_sim.yaml).
  // < 0: the geometry file's calibration value.
  double belt_pretension_n = 720.0;
  double belt_mass_kg = 3.0;
  double sprocket_radius_m = 0.1;        // W1 pitch radius used for belt speed
  double span_modulus_max_n_m2 = 1.5e5;  // belt-span compliance cap (tension / bending)
  // Span contact as a taut string (vehicle.cpp, span_contact): the belt between two wheels is
  // pushed off its chord by the terrain and carries it by its tension (kink forces at the upper
  // hull of the terrain under the span; the detour lengthens the belt, T rises with k_belt).
  // false: the line-pressure model capped at span_modulus_max_n_m2.
  bool span_taut_string = false;
  // The locked vehicle's belt as a fixed loop (issue 15; simulation.cpp): with every wheel, the
  // tensioner included, fixed in the hull, the belt is a loop of fixed length round a rigid
  // polygon: taut-string spans (span_taut_string) and no envelope ramps (belt_envelope_slope 0),
  // so a road wheel beyond an edge hangs on the chord and the vehicle pivots on the corner.
  // Unlocked runs keep the parameters as given. OFF: the ramps and the capped spans are external
  // supports on the unlocked vehicle too, so a physics that drops them for one lock state drops
  // them for both (then 8 of 16, the ditch ratio 1.16); per lock state it is a fit to the score
  // (sim/README.md "Ride validation").
  bool locked_belt_fixed_loop = false;
  // Contact damping of the track rubber as a time constant: c = t_c x the contact's tangent
  // stiffness where that exceeds the material's damping (Table 3.11: the track force fields'
  // damping is 0.01 x their stiffness). 0: the material damping only. Explicit arms cap it at
  // 0.4 m / dt of the carrier (stability), so it takes effect with implicit_arms.
  double contact_damping_time_s = 0.0;
  double belt_bridge_m = 0.12;       // gaps narrower than this are bridged under a wheel
  double belt_envelope_slope = 0.6;  // max ramp slope of the belt over sharp corners (0: off)
  // Load-dependent belt wrap instead of the fixed slope (vehicle.cpp, wrap_update / wrap_solve):
  // a belt of tension T under a wheel pressing with load N bends round a corner by the angle a
  // with sin a = N / (belt_wrap_sides T) (string with a point load: 2 = both sides of the wheel
  // share it), so a loaded wheel follows the belt down a pit edge and an unloaded one is held up
  // by a straight belt. belt_wrap_time_s > 0: N and T of the previous steps, low-passed with this
  // time constant (the lagged feedback has a loop gain k_contact u / T >> 1: unfiltered it
  // oscillates); 0: solved within the step (bisection on q per wheel near a corner, ~2.5x the
  // cost on obstacle runs). Off by default: it makes the locked ditch smoother (sim/README.md).
  bool belt_wrap_from_load = false;
  double belt_wrap_sides = 2.0;
  double belt_wrap_time_s = 0.02;
  double bristle_stiffness_n_m = 20000.0;  // lateral stiction bristle per track half (0: off)
  double bristle_damping_n_s_m = 300.0;
  // Friction circle for the lateral bristles: a track half sliding along its length at friction
  // F_t can hold only sqrt((mu_s N)^2 - F_t^2) sideways (Coulomb friction bounds the resultant,
  // not each direction). false: the lateral cap ignores the along-track friction (the former model:
  // a skid-steer turn must break the full lateral stiction, so the rover cannot turn on sand).
  bool bristle_friction_circle = false;
  int wheel_samples = 24;
  int span_samples = 10;
  int solver_iterations = 10;
  // Backward-Euler coupling of the arms with the contact / belt / spring elements (vehicle.cpp,
  // implicit_arms): removes the arms' numerical mode at the 1 ms step. false: plain explicit.
  bool implicit_arms = false;  // = params/polibot_sim.yaml (why off: there)
  // Shoe-pitch (chordal) excitation of the equivalent belt (vehicle.cpp, shoe_chordal /
  // sprocket_polygon): 26 mm bushing pitch, 17-tooth sprocket (section 3.2.1); 0: off.
  double shoe_pitch_m = 0.0;  // 0.026 = the real bushing pitch; off by default (sim/README.md)
  int sprocket_teeth = 17;
  double belt_base_thickness_m = 0.008;  // support base under the 20 mm treads (section 3.2.1)
  MotorParams motor;
};

struct SideTruth {
  double joint_rad[4] = {};      // theta1..theta4 (BRA, BFA, RSA, FSA), hull-relative, rad
  double normal_load_n[4] = {};  // N3..N6
  double tension_n[2] = {};      // T1 (tight), T2 (slack)
  double sinkage_m = 0.0;
  double slip = 0.0;
  double sprocket_speed_rad_s = 0.0;
  double motor_angle_rad = 0.0;  // motor shaft, integrated
  double current_a = 0.0;
  double drive_torque_nm = 0.0;  // sprocket shaft (gearbox output)
  double spring_force_n[3] = {};
  double spring_length_m[3] = {};
  double track_length_m = 0.0;
  double w3_axle_force_hull[2] = {};  // x (longitudinal), z (vertical), N, force on the W3 axle
  double traction_n = 0.0;
  int8_t material = 0;
  int contacts = 0;
};

struct Pose3 {
  double x = 0, y = 0, yaw = 0;
};

class Vehicle {
 public:
  Vehicle(const VehicleModelParams& params, const VehicleGeometry& geometry, const Terrain& terrain,
          const Pose3& start);
  ~Vehicle();
  Vehicle(const Vehicle&) = delete;
  Vehicle& operator=(const Vehicle&) = delete;

  // One physics step of dt with the motor PWM duties (-1..1, left, right) and bus voltage.
  void step(double dt, const double duty[2], double bus_voltage_v);
  // Imposed drive: from the next step the sprockets turn at omega_rad_s (left, right) exactly,
  // the motor duty is ignored (Scenario::imposed_sprocket_speed). Finite values only.
  void impose_sprocket_speed(const double omega_rad_s[2]);
  // Fix every suspension hinge at its current angle (locked-suspension mode).
  void lock_suspension();
  bool locked() const { return locked_; }

  // Hull kinematics at the vehicle reference point A (sprocket line centre) and at the CoG.
  void hull_position(double out[3]) const;     // point A, world
  void cog_position(double out[3]) const;      // total vehicle CoG estimate (hull CoG), world
  void hull_quaternion(double wxyz[4]) const;  // body to world
  void hull_velocity(double out[3]) const;     // CoG linear velocity, world
  void point_velocity(const double p_body[3],
                      double out[3]) const;  // p in vehicle frame (A origin)
  void hull_angular_velocity_body(double out[3]) const;
  void hull_rpy(double out[3]) const;
  double battery_current_a() const { return battery_current_a_; }
  const SideTruth& side(int s) const { return side_[s]; }
  double sim_time_s() const { return time_s_; }
  const Terrain& terrain() const { return terrain_; }
  const VehicleGeometry& geometry() const { return geo_; }
  const VehicleModelParams& params() const { return p_; }
  double hull_mass_kg() const { return hull_mass_; }

 private:
  struct Impl;
  struct SidePass;  // one side's force pass, in phases (vehicle.cpp)
  void build(const Pose3& start);
  void build_hinges();
  void mass_properties(double hull_inertia[3]);
  void side_forces(int s, double dt, const double duty[2], double vbus);
  VehicleModelParams p_;
  VehicleGeometry geo_;
  const Terrain& terrain_;
  std::unique_ptr<Impl> impl_;
  SideTruth side_[2];
  double hull_mass_ = 0.0;
  double battery_current_a_ = 0.0;
  double time_s_ = 0.0;
  bool locked_ = false;
  bool imposed_drive_ = false;
  double imposed_omega_[2] = {};
};

}  // namespace polibot::sim
