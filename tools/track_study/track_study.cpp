// polibot-track-study: the rover on a segmented track (issue 15 study; not installed).
//
// Question: does a track of discrete shoes (the thesis's multibody track: 56 segments per track,
// section 3.2.3 / Table 3.11) give the ditch crossing of Table 4.15 (VA 0.799 / 0.559, LA
// 1.137 / 0.772 m/s^2 rms, locked / unlocked), where the simulator's equivalent belt gives the
// wrong sign (the locked run 0.21, smoother than the unlocked 0.57)?
//
// Model (one side, planar, x forward, z up; a straight run is symmetric, so one track carries
// half the vehicle): the hull and the four arms on hinges with the springs S1..S3 (the
// simulator's topology and parameters), road wheels as frictionless rims (they turn on
// bearings), all at the geometry file's calibration pose; locked = the hinges held after the
// settle. The sprocket W1 turns on a hinge at an imposed speed (as the thesis's ride runs,
// section 4.2.5.1) and drives the shoes by friction; the idler W2 sits on a slider of the FSA
// pushed out by a constant force (the track tensioner, section 3.2.3.2); the shoes are 8 mm bases
// with one 20 mm tread bar (section 3.2.1) on pin joints; --bend > 0 adds Table 3.11's bending
// stiffness as a Bullet spring (off by default: with it the chain creeps round the wheels by
// itself, see Options). Bullet does the bodies, joints and contacts; this file only builds them,
// applies the springs and measures the hull. It is a study: a half vehicle, and every contact a
// Bullet contact, not the simulator's terramechanics.
//
// Diagnostics of the chain's own excitation (README.md "Where the chain's excitation comes
// from"): --teeth (the sprocket holds the pins in tooth seats instead of driving by friction),
// --drive-gain / --sprocket-inertia (a speed loop through the drivetrain's inertia instead of an
// imposed speed), --tow (the hull towed, the sprocket free), --idler-r (another idler radius),
// --pin-erp / --pin-cfm (soft pin rows).
//
// Output: VA / LA rms and peak-to-peak of the hull (world frame, 10 ms velocity differences at
// 100 Hz, as the simulator's IMU) over the validation's windows: ditch and flat from 95 % of the
// speed until W6 is 0.9 m past the far edge; strips from W6 0.1 m onto them until W3 reaches the
// last one. Exit status: 0 when the window was completed, 1 when the rover did not get through
// it, 2 on a usage error (or an unreadable geometry file).
#include <BulletDynamics/ConstraintSolver/btGeneric6DofSpring2Constraint.h>
#include <btBulletDynamicsCommon.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "polibot/sim/vehicle_geometry.hpp"

namespace {

using polibot::sim::VehicleGeometry;

struct Options {
  std::string geometry;           // the shared geometry file (onboard/suspension/params)
  double dt = 0.00025;            // s, the ride scenarios' step
  int iterations = 60;            // sequential-impulse iterations (a 56-link loop needs many)
  double speed = 0.1;             // m/s, Table 4.15
  double ditch_len = 0.4;         // m, sim/scenarios/ditch.yaml's choice
  double depth = 0.065;           // m, = r3 (section 4.2.5.2)
  std::string terrain = "ditch";  // ditch | flat (the track's own excitation) | strips
  bool locked = true;             // false: the suspension works (arms on springs)
  double duration = 40.0;         // s, the longest a run may take (the strips need ~33 s)
  double tensioner_n = 300;       // N, idler slider force (sets the track tension)
  double track_kg = 3.0;          // kg per track (sim param belt_mass_kg)
  int shoes = 56;                 // section 3.2.3
  double tread_m = 0.02;          // tread bar height (section 3.2.1); 0: flat shoes
  // Pin bending stiffness; Table 3.11: 144.32 N mm/deg = 8.27 N m/rad per 36.5 mm pin (EI / pitch:
  // scale with 56 / shoes). 0 (off) by default, as the README's first runs. As an explicit torque
  // or a Bullet 6-dof spring (bend_mode 1) the chain crept round the wheels by itself (the hull
  // at -0.03 m/s with the sprocket held still), which is numerical; bend_mode 2 does not.
  double bend_nm_rad = 0.0;
  double bend_damping = 0.0;  // N m s/rad; Table 3.11: 1.44 N mm s/deg = 0.083
  // How --bend acts: 1 a Bullet 6-dof spring (creeps, see above), 2 (default) a torque-limited
  // servo of each pin hinge towards straight (bend_servo).
  double bend_mode = 2;
  double friction = 0.9;     // shoe-ground, the thesis's mu_s (Bullet multiplies the bodies')
  double sprocket_mu = 5.0;  // sprocket-shoe: a stand-in for the teeth, high enough not to slip
  // Shoe-ground contact as a spring-damper inside the solver (0: a rigid contact). The thesis's
  // penalty contact (K 2e5 N/mm^2, e 2, c_max 2e3 N s/mm at 1 mm, Eqs. 4.6-4.7) at a shoe's
  // ~100 N: tangent stiffness 2 K delta ~ 9e6 N/m, damping ~3e3 N s/m.
  double contact_k = 9e6, contact_c = 3e3;
  double wheel_k = 0, wheel_c = 0;  // wheel-shoe contact spring-damper (0: rigid)
  // Suspension: the simulator's parameters (sim/params/polibot_sim.yaml).
  double arm_kg[4] = {2.5, 1.2, 1.2, 1.5};    // FSA (+W2, W3), BFA (+W4), BRA (+W5), RSA (+W6)
  double preload_n[3] = {130.0, 0.0, 180.0};  // S1, S2, S3, the multibody's (section 4.2.4.2)
  double spring_damping = 800.0;              // N s/m, 0.8 N s/mm (section 4.2.4.2)
  double travel_rad = 11.5 * M_PI / 180.0;    // arm travel stops (sim: max_arm_travel_deg)
  bool trace = false;                         // a state line every trace_every x 10 ms
  int trace_every = 10;
  // Diagnostic: tow the hull at the speed (a horizontal P force) with the sprocket free, so the
  // chain is driven by the ground, not the sprocket (where does the chain's excitation come from?)
  bool tow = false;
  // Sprocket drive as a speed loop through the drivetrain's inertia instead of an imposed speed:
  // torque drive_gain (omega_ref - omega) on a sprocket of inertia sprocket_inertia (the rotor's
  // reflected inertia, rotor x tau^2). 0: the imposed speed (a hinge motor), as the thesis's runs.
  double drive_gain = 0;        // N m s/rad
  double sprocket_inertia = 0;  // kg m^2; 0: a 1 kg sphere (0.004 kg m^2)
  // The sprocket drives the pins as teeth do (bushings in tooth seats): a pin entering the
  // sprocket's wrap on its pitch circle is pinned to the sprocket (a point-to-point joint) until
  // it leaves the wrap, instead of the friction drive (the sprocket's friction is then 0).
  bool teeth = false;
  // Compliant pins: the plain pin hinge's rows as soft constraints (Bullet's ERP and CFM). A
  // spring k with damper c at the step h is ERP = h k / (c + h k) and, Bullet's CFM acting in
  // units of the row's effective mass m_eff, CFM = m_eff / (h (c + h k)). Table 3.11's shear
  // field (918 N/mm, 9.17 N s/mm; every field has c / k = 0.01 s) at 0.25 ms on two 54 g shoes
  // (m_eff ~ 0.027 kg): ERP 0.024, CFM 0.011. 0 / 0: rigid pins (Bullet's defaults).
  double pin_erp = 0, pin_cfm = 0;
  double idler_travel = 0.03;  // m, the idler slider's travel each way (0: the idler fixed)
  double idler_r = 0;  // m, > 0 replaces the geometry file's idler radius r2 (DESIGN, 39.9 mm)
  std::string csv;     // 100 Hz window samples: t, vx, vz, ax, az, pitch
};

enum : int { kGround = 1, kShoe = 2, kWheel = 4 };
constexpr double kShoeBase = 0.008;  // m, the base under the treads (section 3.2.1)
constexpr double kShoeHalfWidth = 0.06;

struct Circle {
  double x, z, r;
};

// One piece of the loop: an arc on circle c (clockwise from a0 to a1) or a straight span.
struct Piece {
  bool arc;
  int c;
  double a0, a1;
  double x0, z0, x1, z1;
  double len;
};

// The loop round circles in order W1 W2 W3 W4 W5 W6 (clockwise seen with x right, z up: the top
// run goes forward): outer tangent spans and the arcs between them. The same geometry as the
// simulator's belt (sim/src/vehicle.cpp compute_belt, private to that file), kept as a copy on
// purpose: sharing compute_belt was tried (the simulator then validated bit for bit), but the
// study's pin layout shifted below 0.1 mm (the printed loop and pitch did not change) and the
// chaotic 56-body chain turned that into other figures (6 s on flat ground: VA 0.891 -> 1.064).
// Every figure in README.md used this layout.
std::vector<Piece> envelope(const std::vector<Circle>& e) {
  const int k = static_cast<int>(e.size());
  std::vector<Piece> span(k);
  for (int i = 0; i < k; ++i) {
    const Circle& a = e[i];
    const Circle& b = e[(i + 1) % k];
    const double dx = b.x - a.x, dz = b.z - a.z, d = std::hypot(dx, dz);
    const double ux = dx / d, uz = dz / d;
    // Outward normal: on the left of travel for this clockwise loop, n.u = (r_a - r_b) / d.
    const double h = (a.r - b.r) / d, g = std::sqrt(std::max(0.0, 1 - h * h));
    const double nx = h * ux - g * uz, nz = h * uz + g * ux;
    span[i] = {false, i, 0, 0, a.x + a.r * nx, a.z + a.r * nz, b.x + b.r * nx, b.z + b.r * nz, 0};
    span[i].len = std::hypot(span[i].x1 - span[i].x0, span[i].z1 - span[i].z0);
  }
  std::vector<Piece> loop;
  for (int i = 0; i < k; ++i) {
    const Piece& in = span[(i + k - 1) % k];
    const Piece& out = span[i];
    const double a0 = std::atan2(in.z1 - e[i].z, in.x1 - e[i].x);
    // Clockwise wrap in [0, 2 pi); W4 / W5 sit a hair inside the W3-W6 line: a zero arc.
    double wrap = std::remainder(a0 - std::atan2(out.z0 - e[i].z, out.x0 - e[i].x), 2 * M_PI);
    if (wrap < 0) wrap = wrap < -0.2 ? wrap + 2 * M_PI : 0.0;
    loop.push_back({true, i, a0, a0 - wrap, 0, 0, 0, 0, wrap * e[i].r});
    loop.push_back(out);
  }
  return loop;
}

btVector3 point_at(const std::vector<Piece>& loop, const std::vector<Circle>& e, double t) {
  for (const Piece& p : loop) {
    if (t <= p.len || &p == &loop.back()) {
      const double f = p.len > 0 ? std::min(1.0, t / p.len) : 0;
      if (!p.arc) return btVector3(p.x0 + f * (p.x1 - p.x0), 0, p.z0 + f * (p.z1 - p.z0));
      const double a = p.a0 - f * (p.a0 - p.a1);
      return btVector3(e[p.c].x + e[p.c].r * std::cos(a), 0, e[p.c].z + e[p.c].r * std::sin(a));
    }
    t -= p.len;
  }
  return btVector3(0, 0, 0);
}

// n pins equally spaced on the envelope. The rims are inflated to r / cos(half the pitch angle)
// so that the shoes' chords are tangent to the wheels (fixed point over the pitch).
std::vector<btVector3> pins_on_envelope(const std::vector<Circle>& c, int n, double* pitch) {
  double s = 0.04;
  std::vector<Circle> e;
  std::vector<Piece> loop;
  for (int iter = 0; iter < 20; ++iter) {
    e = c;
    for (auto& ci : e) ci.r = ci.r / std::cos(std::min(1.2, s / (2 * ci.r)));
    loop = envelope(e);
    double total = 0;
    for (const Piece& p : loop) total += p.len;
    s = total / n;
  }
  std::vector<btVector3> pts;
  for (int m = 0; m < n; ++m) pts.push_back(point_at(loop, e, m * s));
  *pitch = s;
  return pts;
}

double pitch_of(const btRigidBody* b) {
  const btMatrix3x3& r = b->getCenterOfMassTransform().getBasis();
  return std::atan2(r[0][2], r[0][0]);  // rotation about +y (nose down +)
}

struct Stats {
  double ss = 0, mn = 1e9, mx = -1e9, sum = 0;
  int n = 0;
  void add(double v) {
    ss += v * v;
    sum += v;
    mn = std::min(mn, v);
    mx = std::max(mx, v);
    ++n;
  }
  double rms() const { return n ? std::sqrt(ss / n) : NAN; }
  double p2p() const { return n ? mx - mn : NAN; }
  double mean() const { return n ? sum / n : NAN; }
};

// The ditch's RMS split into the crossing's phases by where the first and last road wheels are
// (as polibot-sim validate's `phases`: W3 and W6 at their calibration offsets in the hull frame,
// so the arms' travel does not move the boundaries): approach (W3 before the ditch), front (W3
// over it), straddle (W3 past it, W6 not yet on it), rear (W6 over it), out (W6 past it).
struct Phases {
  double va[5] = {}, la[5] = {};
  static int of(double x_w3, double x_w6, double e0, double e1) {
    if (x_w3 < e0) return 0;
    if (x_w3 < e1) return 1;
    if (x_w6 < e0) return 2;
    return x_w6 < e1 ? 3 : 4;
  }
  void add(int p, double az, double ax) {
    va[p] += az * az;
    la[p] += ax * ax;
  }
  void print() const {
    double sv = 0, sl = 0;
    for (int i = 0; i < 5; ++i) sv += va[i], sl += la[i];
    if (sv <= 0 || sl <= 0) return;
    std::printf("phases (approach front straddle rear out) VA shares");
    for (double v : va) std::printf(" %.2f", v / sv);
    std::printf("  LA shares");
    for (double v : la) std::printf(" %.2f", v / sl);
    std::printf("\n");
  }
};

class TrackStudy {
 public:
  explicit TrackStudy(const Options& o)
      : o_(o), g_(polibot::sim::load_vehicle_geometry(o.geometry)) {
    if (o.idler_r > 0) g_.radius_m[1] = o.idler_r;
    world_.setGravity(btVector3(0, 0, -9.81));
    world_.getSolverInfo().m_numIterations = o.iterations;
    // Split impulse at every depth: penetration recovery must not add momentum to 54 g shoes.
    world_.getSolverInfo().m_splitImpulse = 1;
    world_.getSolverInfo().m_splitImpulsePenetrationThreshold = 0.0;
    build_ground();
    layout_pins();
    build_vehicle();
    build_track();
  }
  ~TrackStudy();
  int run();

 private:
  btRigidBody* add(btCollisionShape* sh, double mass, const btTransform& t, int group, int mask,
                   double friction, const btVector3* inertia = nullptr);
  void add_joint(btTypedConstraint* j) {
    world_.addConstraint(j, true);
    joints_.push_back(j);
  }
  btVector3 hull_point(double hx, double hz) const { return hull0_ * btVector3(hx, 0, hz); }
  void build_ground();
  void layout_pins();
  void build_vehicle();
  btRigidBody* add_arm(int a, const btVector3& com, int wheel, const btVector3& pivot,
                       btRigidBody* parent);
  void build_idler();
  void build_track();
  void springs();
  void bend_servo();
  void lock_suspension();
  double sprocket_angle(const btVector3& p, double* radius) const;
  void add_shoe(const btVector3& a, const btVector3& b);
  void add_pin(btRigidBody* a, btRigidBody* b, const btVector3& p);
  void apply_forces(double v);
  void trace_line(double t, const btVector3& vel, const btVector3& acc) const;

  Options o_;
  VehicleGeometry g_;
  btDefaultCollisionConfiguration config_;
  btCollisionDispatcher dispatcher_{&config_};
  btDbvtBroadphase broadphase_;
  btSequentialImpulseConstraintSolver solver_;
  btDiscreteDynamicsWorld world_{&dispatcher_, &broadphase_, &solver_, &config_};
  std::vector<std::unique_ptr<btCollisionShape>> shapes_;
  std::vector<btRigidBody*> bodies_;
  std::vector<btTypedConstraint*> joints_;
  btTransform hull0_;  // the hull frame (origin A) at the start
  btRigidBody* hull_ = nullptr;
  btRigidBody* arm_[4] = {};          // FSA, BFA, BRA, RSA
  btHingeConstraint* hinge_[4] = {};  // D hull-FSA, F hull-BFA, F BFA-BRA, E hull-RSA
  struct Spring {  // S1 (J on BFA, H on BRA), S2 (C hull, L RSA), S3 (B hull, N FSA)
    btRigidBody* body[2];
    btVector3 local[2];  // attachment points in the bodies' CoM frames
    double l_max, k, preload;
  } spring_[3];
  std::vector<btVector3> pin_;  // pin positions at the start (world)
  btRigidBody* sprocket_ = nullptr;
  btRigidBody* idler_ = nullptr;
  btHingeConstraint* drive_ = nullptr;
  btVector3 slide_;  // tensioner direction in the FSA's frame
  std::vector<btRigidBody*> shoe_;
  std::vector<btHingeConstraint*> pins_;  // shoe-shoe hinges with the bending servo
  double pitch_ = 0;
  btVector3 a_local_;  // point A in the hull's CoM frame
  // Tooth drive (--teeth): pin j joins shoe_[j] and shoe_[j+1] at pin_local_[j] in shoe_[j]'s
  // frame; seat_[j] is its joint to the sprocket while engaged (else null). The wrap in the hull
  // frame: angle in_ (first pin on the sprocket at the start), sector wrap_ (signed by dir_).
  std::vector<btVector3> pin_local_;
  std::vector<btPoint2PointConstraint*> seat_;
  double seat_r_ = 0, in_ = 0, wrap_ = 0, dir_ = 1;
  void setup_teeth();
  void teeth_step();
  double edge0_ = 3.0, edge1_ = 3.4;  // ditch edges, m
};

TrackStudy::~TrackStudy() {
  for (auto* j : seat_) {
    if (!j) continue;
    world_.removeConstraint(j);
    delete j;
  }
  for (auto* j : joints_) {
    world_.removeConstraint(j);
    delete j;
  }
  for (auto* b : bodies_) {
    world_.removeRigidBody(b);
    delete b->getMotionState();
    delete b;
  }
}

btRigidBody* TrackStudy::add(btCollisionShape* sh, double mass, const btTransform& t, int group,
                             int mask, double friction, const btVector3* inertia) {
  shapes_.emplace_back(sh);
  btVector3 in(0, 0, 0);
  if (mass > 0) {
    if (inertia)
      in = *inertia;
    else
      sh->calculateLocalInertia(mass, in);
  }
  btRigidBody::btRigidBodyConstructionInfo ci(mass, new btDefaultMotionState(t), sh, in);
  ci.m_friction = friction;
  auto* b = new btRigidBody(ci);
  if (mass > 0) {  // planar: x, z and the pitch only
    b->setLinearFactor(btVector3(1, 0, 1));
    b->setAngularFactor(btVector3(0, 1, 0));
    b->setActivationState(DISABLE_DEACTIVATION);
  }
  world_.addRigidBody(b, group, mask);
  bodies_.push_back(b);
  return b;
}

void TrackStudy::build_ground() {
  auto box = [&](double x0, double x1, double top) {
    btTransform t;
    t.setIdentity();
    t.setOrigin(btVector3(0.5 * (x0 + x1), 0, top - 0.5));
    btRigidBody* b = add(new btBoxShape(btVector3(0.5 * (x1 - x0), 0.2, 0.5)), 0, t, kGround, kShoe,
                         o_.friction);
    if (o_.contact_k > 0) b->setContactStiffnessAndDamping(o_.contact_k, o_.contact_c);
  };
  edge1_ = edge0_ + o_.ditch_len;
  if (o_.terrain == "flat") {
    box(-5, 20, 0);
  } else if (o_.terrain == "strips") {
    // Section 4.2.4.2: 60 mm strips 100 mm apart, 65..125 mm high; as sim/src/terrain.cpp's
    // strips (16, rising by equal steps and falling back: Fig. 4.23's sequence is not given).
    box(-5, 20, 0);
    const int count = 16, half = count / 2;
    for (int k = 0; k < count; ++k) {
      const int up = k < half ? k : count - 1 - k;
      const double x = edge0_ + k * 0.16;
      box(x, x + 0.06, 0.065 + 0.06 * std::min(1.0, up / double(half - 1)));
    }
    edge1_ = edge0_ + count * 0.16;
  } else {
    box(-5, edge0_, 0);
    box(edge0_, edge1_, -o_.depth);
    box(edge1_, 20, 0);
  }
}

// The pins round the wheels at the calibration pose (hull frame at A: x 1.92 m, or 2.42 m on
// the strips, as the scenario files), and the vehicle lifted so the lowest tread is 1 mm clear
// (the inflated rims lift the pins).
void TrackStudy::layout_pins() {
  hull0_.setIdentity();
  hull0_.setRotation(btQuaternion(btVector3(0, 1, 0), g_.calibration_pitch_rad));
  hull0_.setOrigin(btVector3(o_.terrain == "strips" ? 2.42 : 1.92, 0, g_.calibration_z_a_m));
  std::vector<Circle> circ;
  for (int i = 0; i < 6; ++i) {
    const btVector3 c = hull_point(g_.wheel[i].x, g_.wheel[i].z);
    circ.push_back({c.x(), c.z(), g_.radius_m[i]});
  }
  pin_ = pins_on_envelope(circ, o_.shoes, &pitch_);
  double zmin = 1e9;
  for (const auto& p : pin_) zmin = std::min(zmin, p.z());
  const double base = o_.terrain == "strips" ? 0.065 : 0.0;  // the first strip's top
  const btVector3 lift(0, 0, base + kShoeBase + o_.tread_m + 0.001 - zmin);
  for (auto& p : pin_) p += lift;
  hull0_.setOrigin(hull0_.getOrigin() + lift);
}

// Hull, the four arms on their hinges (the simulator's topology: D, F, F on the bogie, E), the
// sprocket W1 on its driven hinge, the idler W2 on the FSA's tensioner slider, the springs.
// Masses: half of 97 kg (section 4.2.4.1) less the track, the arms (the simulator's 2.5 / 1.2 /
// 1.2 / 1.5 kg, CoMs at the mean of the hinge and the wheel centres, as vehicle.cpp), 1 kg
// sprocket, 0.5 kg idler; the hull's CoM puts the side's CoG at Table 4.6's, its inertia makes
// the side's Iyy half of Table 4.12's 6.3 kg m^2 (at least 0.3).
void TrackStudy::build_vehicle() {
  auto w = [&](int i) { return hull_point(g_.wheel[i].x, g_.wheel[i].z); };
  auto pt = [&](const polibot::sim::Point2& p) { return hull_point(p.x, p.z); };
  const btVector3 com[4] = {
      (pt(g_.hinge_d) + w(1) + w(2)) / 3.0, (pt(g_.hinge_f) + 2.0 * w(3)) / 3.0,
      (pt(g_.hinge_f) + 2.0 * w(4)) / 3.0, (pt(g_.hinge_e) + 2.0 * w(5)) / 3.0};
  const double side = 0.5 * 97.0, g2 = 0.06 * 0.06;
  const btVector3 cog = pt(g_.cog);
  double m_hull = side - o_.track_kg - 1.0 - 0.5, iyy = 0.5 * 6.3;
  btVector3 moment = cog * side - w(0) * 1.0 - w(1) * 0.5;
  for (const auto& p : pin_) moment -= p * (o_.track_kg / o_.shoes);
  for (int a = 0; a < 4; ++a) {
    m_hull -= o_.arm_kg[a];
    moment -= com[a] * o_.arm_kg[a];
    iyy -= o_.arm_kg[a] * ((com[a] - cog).length2() + g2);
  }
  for (const auto& p : pin_) iyy -= (o_.track_kg / o_.shoes) * (p - cog).length2();
  const btVector3 hull_com = moment / m_hull;
  iyy = std::max(0.3, iyy - m_hull * (hull_com - cog).length2());
  btTransform t = hull0_;
  t.setOrigin(hull_com);
  const btVector3 inertia(1.0, iyy, 1.0);
  hull_ = add(new btSphereShape(0.01), m_hull, t, 0, 0, 0.0, &inertia);  // collides with nothing
  a_local_ = hull_->getCenterOfMassTransform().inverse() * hull0_.getOrigin();
  arm_[0] = add_arm(0, com[0], 2, pt(g_.hinge_d), hull_);
  arm_[1] = add_arm(1, com[1], 3, pt(g_.hinge_f), hull_);
  arm_[2] = add_arm(2, com[2], 4, pt(g_.hinge_f), arm_[1]);
  arm_[3] = add_arm(3, com[3], 5, pt(g_.hinge_e), hull_);
  t.setOrigin(w(0));
  const btVector3 sprocket_in(o_.sprocket_inertia, o_.sprocket_inertia, o_.sprocket_inertia);
  sprocket_ = add(new btSphereShape(g_.radius_m[0]), 1.0, t, kWheel, kShoe, o_.sprocket_mu,
                  o_.sprocket_inertia > 0 ? &sprocket_in : nullptr);
  const btVector3 axis(0, 1, 0);
  drive_ =
      new btHingeConstraint(*hull_, *sprocket_, hull_->getCenterOfMassTransform().inverse() * w(0),
                            btVector3(0, 0, 0), axis, axis);
  add_joint(drive_);
  build_idler();
  const polibot::sim::Point2 ends[3][2] = {{g_.j, g_.h}, {g_.c, g_.l}, {g_.b, g_.n}};
  btRigidBody* on[3][2] = {{arm_[1], arm_[2]}, {hull_, arm_[3]}, {hull_, arm_[0]}};
  for (int k = 0; k < 3; ++k) {
    Spring& sp = spring_[k];
    for (int e = 0; e < 2; ++e) {
      sp.body[e] = on[k][e];
      sp.local[e] = on[k][e]->getCenterOfMassTransform().inverse() * pt(ends[k][e]);
    }
    sp.l_max = g_.spring[k].l_max_m;
    sp.k = g_.spring[k].stiffness_n_m;
    sp.preload = o_.preload_n[k];
  }
  if (o_.wheel_k > 0)
    for (btRigidBody* b : {sprocket_, idler_, arm_[0], arm_[1], arm_[2], arm_[3]})
      b->setContactStiffnessAndDamping(o_.wheel_k, o_.wheel_c);
}

// Arm a (CoM com, carrying road wheel `wheel` as a frictionless rim) hinged to parent at pivot,
// within +-travel of the calibration pose.
btRigidBody* TrackStudy::add_arm(int a, const btVector3& com, int wheel, const btVector3& pivot,
                                 btRigidBody* parent) {
  auto* comp = new btCompoundShape();
  btTransform lt;
  lt.setIdentity();
  lt.setOrigin(hull_point(g_.wheel[wheel].x, g_.wheel[wheel].z) - com);
  auto* rim = new btSphereShape(g_.radius_m[wheel]);  // planar: a sphere is the wheel's circle
  shapes_.emplace_back(rim);
  comp->addChildShape(lt, rim);
  btTransform t = hull0_;
  t.setOrigin(com);
  const double ia = o_.arm_kg[a] * 0.06 * 0.06;  // the simulator's arm_gyration_m
  const btVector3 inertia(ia, ia, ia);
  btRigidBody* arm = add(comp, o_.arm_kg[a], t, kWheel, kShoe, 0.0, &inertia);
  const btVector3 axis(0, 1, 0);
  hinge_[a] =
      new btHingeConstraint(*parent, *arm, parent->getCenterOfMassTransform().inverse() * pivot,
                            arm->getCenterOfMassTransform().inverse() * pivot, axis, axis);
  hinge_[a]->setLimit(-o_.travel_rad, o_.travel_rad);
  add_joint(hinge_[a]);
  return arm;
}

// The idler W2 on a slider of the FSA along W3 -> W2, +-30 mm (the tensioner).
void TrackStudy::build_idler() {
  btTransform idT = hull0_;
  idT.setOrigin(hull_point(g_.wheel[1].x, g_.wheel[1].z));
  idler_ = add(new btSphereShape(g_.radius_m[1]), 0.5, idT, kWheel, kShoe, 0.0);
  slide_ = idT.getOrigin() - hull_point(g_.wheel[2].x, g_.wheel[2].z);
  slide_.normalize();
  const btVector3 xw = slide_, yw(0, 1, 0), zw = xw.cross(yw);
  slide_ = arm_[0]->getCenterOfMassTransform().getBasis().transpose() * xw;
  const btMatrix3x3 basis(xw.x(), yw.x(), zw.x(), xw.y(), yw.y(), zw.y(), xw.z(), yw.z(), zw.z());
  const btTransform fw(basis, idT.getOrigin());
  btRigidBody* fsa = arm_[0];
  auto* sl = new btSliderConstraint(*fsa, *idler_, fsa->getCenterOfMassTransform().inverse() * fw,
                                    idler_->getCenterOfMassTransform().inverse() * fw, true);
  sl->setLowerLinLimit(-o_.idler_travel);
  sl->setUpperLinLimit(o_.idler_travel);
  sl->setLowerAngLimit(0);
  sl->setUpperAngLimit(0);
  add_joint(sl);
}

void TrackStudy::build_track() {
  for (int i = 0; i < o_.shoes; ++i) add_shoe(pin_[i], pin_[(i + 1) % o_.shoes]);
  for (int i = 0; i < o_.shoes; ++i)
    add_pin(shoe_[i], shoe_[(i + 1) % o_.shoes], pin_[(i + 1) % o_.shoes]);
  if (o_.teeth) setup_teeth();
}

// A point's angle about the sprocket's centre in the hull's frame (x forward, z up), and its
// distance from the centre.
double TrackStudy::sprocket_angle(const btVector3& p, double* radius) const {
  const btVector3 rel = hull_->getCenterOfMassTransform().getBasis().transpose() *
                        (p - sprocket_->getCenterOfMassPosition());
  *radius = std::hypot(rel.x(), rel.z());
  return std::atan2(rel.z(), rel.x());
}

// The wrap from the pins that sit on the sprocket's pitch circle at the start (in loop order,
// the order the chain runs in).
void TrackStudy::setup_teeth() {
  sprocket_->setFriction(0.0);
  const int n = o_.shoes;
  std::vector<int> on;
  double r = 0;
  for (int i = 0; i < n; ++i) {
    pin_local_.push_back(shoe_[i]->getCenterOfMassTransform().inverse() * pin_[(i + 1) % n]);
    seat_.push_back(nullptr);
  }
  double rmin = 1e9;  // the pins on the wrap sit on the pitch circle, those off it farther out
  for (int i = 0; i < n; ++i) {
    sprocket_angle(pin_[i], &r);
    rmin = std::min(rmin, r);
  }
  for (int i = 0; i < n; ++i) {
    sprocket_angle(pin_[(i + 1) % n], &r);
    if (std::fabs(r - rmin) < 5e-4) on.push_back(i);
  }
  if (on.size() < 2) throw std::runtime_error("tooth drive: fewer than two pins on the sprocket");
  // The run may wrap past index n-1: start at the pin whose predecessor is not on the sprocket.
  int first = on.front(), last = on.back();
  for (size_t k = 1; k < on.size(); ++k)
    if (on[k] != on[k - 1] + 1) first = on[k], last = on[k - 1];
  seat_r_ = rmin;
  in_ = sprocket_angle(pin_[(first + 1) % n], &r);
  const double out = sprocket_angle(pin_[(last + 1) % n], &r);
  const double d = std::remainder(out - in_, 2 * M_PI);
  dir_ = d < 0 ? -1 : 1;
  wrap_ = std::fabs(d);
  std::printf("# tooth drive: %zu pins on the sprocket, seat radius %.1f mm, wrap %.0f deg\n",
              on.size(), seat_r_ * 1e3, wrap_ * 57.2958);
}

// Engage a pin that has reached the pitch circle inside the wrap; release it past the exit.
void TrackStudy::teeth_step() {
  const double step = 2 * std::asin(0.5 * pitch_ / seat_r_);  // one pitch, rad
  for (size_t j = 0; j < seat_.size(); ++j) {
    const btVector3 p = shoe_[j]->getCenterOfMassTransform() * pin_local_[j];
    double r = 0;
    const double s = dir_ * std::remainder(sprocket_angle(p, &r) - in_, 2 * M_PI);
    if (seat_[j] && (s > wrap_ + 0.1 * step || std::fabs(r - seat_r_) > 0.01)) {
      world_.removeConstraint(seat_[j]);
      delete seat_[j];
      seat_[j] = nullptr;
    } else if (!seat_[j] && s > -0.1 * step && s < wrap_ - 0.5 * step &&
               std::fabs(r - seat_r_) < 0.003) {
      seat_[j] = new btPoint2PointConstraint(*shoe_[j], *sprocket_, pin_local_[j],
                                             sprocket_->getCenterOfMassTransform().inverse() * p);
      world_.addConstraint(seat_[j], true);
    }
  }
}

// Spring-dampers S1..S3 as the simulator's (vehicle.cpp springs): preload + k (L_max - L) - c L'
// below L_max, never pulling; at the top-out (L > L_max) and the bump stop (L < 0.45 L_max, the
// simulator's spring_min_length_fraction) a stiff stop (2e5 N/m) holds the arm.
void TrackStudy::springs() {
  const double k_stop = 2e5;
  for (const Spring& sp : spring_) {
    const btVector3 p0 = sp.body[0]->getCenterOfMassTransform() * sp.local[0];
    const btVector3 p1 = sp.body[1]->getCenterOfMassTransform() * sp.local[1];
    btVector3 d = p1 - p0;
    const double len = d.length();
    d /= len;
    const btVector3 v0 =
        sp.body[0]->getVelocityInLocalPoint(p0 - sp.body[0]->getCenterOfMassPosition());
    const btVector3 v1 =
        sp.body[1]->getVelocityInLocalPoint(p1 - sp.body[1]->getCenterOfMassPosition());
    const double ldot = (v1 - v0).dot(d);
    double f = std::max(
        0.0, sp.preload + sp.k * (sp.l_max - std::min(len, sp.l_max)) - o_.spring_damping * ldot);
    if (len > sp.l_max) f -= k_stop * (len - sp.l_max);
    if (len < 0.45 * sp.l_max) f += k_stop * (0.45 * sp.l_max - len);
    sp.body[1]->applyForce(d * f, p1 - sp.body[1]->getCenterOfMassPosition());
    sp.body[0]->applyForce(-d * f, p0 - sp.body[0]->getCenterOfMassPosition());
  }
}

// Locked: every hinge held at its angle (after the settle, as the simulator does).
void TrackStudy::lock_suspension() {
  for (btHingeConstraint* h : hinge_) {
    const double phi = h->getHingeAngle();
    h->setLimit(phi, phi);
  }
}

// A shoe from pin a to pin b: the 8 mm base and one 20 mm tread bar across it (section 3.2.1;
// the tread's length along the track, 40 % of the shoe, is not stated: DESIGN).
void TrackStudy::add_shoe(const btVector3& a, const btVector3& b) {
  btVector3 u = b - a;
  const double len = u.length();
  u /= len;
  const btVector3 nout(-u.z(), 0, u.x());  // outward: left of travel on the clockwise loop
  btTransform t;
  t.setIdentity();
  t.setRotation(btQuaternion(btVector3(0, 1, 0), std::atan2(-u.z(), u.x())));  // local z = nout
  t.setOrigin(0.5 * (a + b) + nout * (0.5 * kShoeBase));
  auto* sc = new btCompoundShape();
  btTransform lt;
  lt.setIdentity();
  auto* base = new btBoxShape(btVector3(0.5 * len * 0.97, kShoeHalfWidth, 0.5 * kShoeBase));
  shapes_.emplace_back(base);
  sc->addChildShape(lt, base);
  if (o_.tread_m > 0) {
    lt.setOrigin(btVector3(0, 0, 0.5 * kShoeBase + 0.5 * o_.tread_m));
    auto* tread = new btBoxShape(btVector3(0.2 * len, kShoeHalfWidth, 0.5 * o_.tread_m));
    shapes_.emplace_back(tread);
    sc->addChildShape(lt, tread);
  }
  const double m = o_.track_kg / o_.shoes;
  btVector3 in;
  btBoxShape(btVector3(0.5 * len, kShoeHalfWidth, 0.5 * kShoeBase)).calculateLocalInertia(m, in);
  shoe_.push_back(add(sc, m, t, kShoe, kGround | kWheel, 1.0, &in));
}

// Pin joint at p: a hinge about y, or (bending stiffness given) a spring about y inside the
// solver whose rest state is the straight chain (frames in each shoe's own axes).
void TrackStudy::add_pin(btRigidBody* a, btRigidBody* b, const btVector3& p) {
  if (o_.bend_nm_rad <= 0) {  // the default: a plain pin (the results in README.md)
    const btVector3 pa = a->getCenterOfMassTransform().inverse() * p;
    const btVector3 pb = b->getCenterOfMassTransform().inverse() * p;
    if (o_.pin_erp > 0 || o_.pin_cfm > 0) {  // a ball joint (planar bodies: a pin) with soft rows
      auto* j = new btPoint2PointConstraint(*a, *b, pa, pb);  // the hinge ignores a row CFM
      if (o_.pin_erp > 0) j->setParam(BT_CONSTRAINT_ERP, o_.pin_erp);
      if (o_.pin_cfm > 0) j->setParam(BT_CONSTRAINT_CFM, o_.pin_cfm);
      add_joint(j);
      return;
    }
    const btVector3 axis(0, 1, 0);
    add_joint(new btHingeConstraint(*a, *b, pa, pb, axis, axis));
    return;
  }
  if (o_.bend_mode == 2) {
    // Frames in each shoe's own axes (hinge z = body y): the hinge angle is the bend, 0 straight.
    const btQuaternion z_to_y(btVector3(1, 0, 0), -M_PI / 2);
    btTransform fa(z_to_y, a->getCenterOfMassTransform().inverse() * p);
    btTransform fb(z_to_y, b->getCenterOfMassTransform().inverse() * p);
    auto* h = new btHingeConstraint(*a, *b, fa, fb);
    add_joint(h);
    pins_.push_back(h);
    return;
  }
  btTransform fa, fb;
  fa.setIdentity();
  fb.setIdentity();
  fa.setOrigin(a->getCenterOfMassTransform().inverse() * p);
  fb.setOrigin(b->getCenterOfMassTransform().inverse() * p);
  auto* j = new btGeneric6DofSpring2Constraint(*a, *b, fa, fb);
  j->setLinearLowerLimit(btVector3(0, 0, 0));
  j->setLinearUpperLimit(btVector3(0, 0, 0));
  j->setAngularLowerLimit(btVector3(0, 1, 0));  // y free (lower > upper), x and z locked
  j->setAngularUpperLimit(btVector3(0, -1, 0));
  j->enableSpring(4, true);
  j->setStiffness(4, o_.bend_nm_rad);
  j->setDamping(4, o_.bend_damping);
  j->setEquilibriumPoint(4, 0.0);
  add_joint(j);
}

// Bending stiffness as a servo in the solver (bend_mode 2): each pin's motor drives its bend
// back towards straight at the rate bend / t_c (t_c = 0.01 s, Table 3.11's damping-to-stiffness
// ratio) with at most the elastic torque k |bend|. It never pushes harder than the spring would,
// and the solver applies it implicitly, so it cannot pump energy into the chain as an explicit
// torque did.
void TrackStudy::bend_servo() {
  const double tc = 0.01;
  for (btHingeConstraint* h : pins_) {
    const double bend = h->getHingeAngle();
    h->enableAngularMotor(true, -bend / tc, o_.bend_nm_rad * std::fabs(bend) * o_.dt);
  }
}

void TrackStudy::apply_forces(double v) {
  if (o_.tow) {  // 2,000 N per m/s of speed error on the hull, the sprocket turning freely
    drive_->enableAngularMotor(false, 0, 0);
    hull_->applyCentralForce(btVector3(2000.0 * (v - hull_->getLinearVelocity().x()), 0, 0));
  } else if (o_.drive_gain > 0) {  // torque about +y on the sprocket, the reaction on the hull
    const double w = sprocket_->getAngularVelocity().y() - hull_->getAngularVelocity().y();
    const double tau = o_.drive_gain * (v / g_.radius_m[0] - w);
    drive_->enableAngularMotor(false, 0, 0);
    sprocket_->applyTorque(btVector3(0, tau, 0));
    hull_->applyTorque(btVector3(0, -tau, 0));
  } else {
    drive_->enableAngularMotor(true, -v / g_.radius_m[0], 1e3 * o_.dt);  // hinge sign: measured
  }
  const btVector3 slide = arm_[0]->getCenterOfMassTransform().getBasis() * slide_;
  idler_->applyCentralForce(slide * o_.tensioner_n);
  arm_[0]->applyForce(-slide * o_.tensioner_n,
                      idler_->getCenterOfMassPosition() - arm_[0]->getCenterOfMassPosition());
  springs();
  if (o_.bend_mode == 2 && o_.bend_nm_rad > 0) bend_servo();
  if (o_.teeth) teeth_step();
}

void TrackStudy::trace_line(double t, const btVector3& vel, const btVector3& acc) const {
  const btVector3 a = hull_->getCenterOfMassTransform() * a_local_;  // point A (hull frame origin)
  double vb = 0, vt = 0;
  int nb = 0, nt = 0;
  for (auto* sh : shoe_) {
    const double z = sh->getCenterOfMassPosition().z();
    if (z < 0.04) vb += sh->getLinearVelocity().x(), ++nb;
    if (z > 0.35) vt += sh->getLinearVelocity().x(), ++nt;
  }
  std::printf(
      "%.2f x %.4f z %.4f pitch %.2f vx %.3f az %.2f ax %.2f shoes vx bottom %.3f top %.3f arms "
      "mrad %.2f %.2f %.2f %.2f A %.4f %.4f\n",
      t, hull_->getCenterOfMassPosition().x(), hull_->getCenterOfMassPosition().z(),
      pitch_of(hull_) * 57.2958, vel.x(), acc.z(), acc.x(), nb ? vb / nb : NAN, nt ? vt / nt : NAN,
      hinge_[0]->getHingeAngle() * 1e3, hinge_[1]->getHingeAngle() * 1e3,
      hinge_[2]->getHingeAngle() * 1e3, hinge_[3]->getHingeAngle() * 1e3, a.x(), a.z());
}

int TrackStudy::run() {
  std::printf("# %d shoes, pitch %.1f mm, %.3f kg each, loop %.3f m (L_nom %.3f m), %s\n", o_.shoes,
              pitch_ * 1e3, o_.track_kg / o_.shoes, pitch_ * o_.shoes, g_.track_length_m,
              o_.terrain.c_str());
  std::printf("# suspension %s\n", o_.locked ? "locked (after the settle)" : "unlocked");
  const double settle = 2.0, ramp = 0.5;  // s at rest, s to the speed
  const int n_steps = static_cast<int>(std::lround(o_.duration / o_.dt));
  const int every = static_cast<int>(std::lround(0.01 / o_.dt));  // 100 Hz samples
  // W3 / W6 at their calibration offsets from A (as the validation's windows, x of A).
  const btTransform inv = hull_->getCenterOfMassTransform().inverse();
  const btVector3 w3_local = inv * hull_point(g_.wheel[2].x, g_.wheel[2].z);
  const btVector3 w6_local = inv * hull_point(g_.wheel[5].x, g_.wheel[5].z);
  // Ditch / flat: until W6 is 0.9 m past the far edge. Strips (validation.cpp case_window):
  // from W6 0.1 m past the first strip's start until W3 reaches the last strip's end.
  const bool strips = o_.terrain == "strips";
  const double x_start = strips ? edge0_ + 0.1 : -1e9;
  const double x_end = strips ? edge1_ : edge1_ + 0.9;
  FILE* csv = o_.csv.empty() ? nullptr : std::fopen(o_.csv.c_str(), "w");
  btVector3 v_prev = hull_->getLinearVelocity();
  Stats va, la, vx;
  Phases phases;
  bool at_speed = false, done = false;
  for (int k = 0; k < n_steps && !done; ++k) {
    const double t = k * o_.dt;
    if (o_.locked && k == static_cast<int>(std::lround(settle / o_.dt))) lock_suspension();
    apply_forces(t < settle ? 0.0 : o_.speed * std::min(1.0, (t - settle) / ramp));
    world_.stepSimulation(o_.dt, 0, o_.dt);
    if ((k + 1) % every) continue;
    const btVector3 vel = hull_->getLinearVelocity();
    const btVector3 acc = (vel - v_prev) / 0.01;
    v_prev = vel;
    const double x_w6 = (hull_->getCenterOfMassTransform() * w6_local).x();
    const double x_w3 = (hull_->getCenterOfMassTransform() * w3_local).x();
    const double x_lead = strips ? x_w3 : x_w6;
    at_speed = at_speed || (t > settle && vel.x() >= 0.95 * o_.speed);
    done = at_speed && x_lead >= x_end;
    if (at_speed && !done && x_w6 >= x_start) {
      va.add(acc.z());
      la.add(acc.x());
      phases.add(Phases::of(x_w3, x_w6, edge0_, edge1_), acc.z(), acc.x());
      vx.add(vel.x());
      if (csv)
        std::fprintf(csv, "%.3f %.5f %.5f %.4f %.4f %.4f\n", t + o_.dt, vel.x(), vel.z(), acc.x(),
                     acc.z(), pitch_of(hull_));
    }
    if (o_.trace && (k + 1) % (every * o_.trace_every) == 0) trace_line(t + o_.dt, vel, acc);
  }
  if (csv) std::fclose(csv);
  std::printf("VA rms %.3f p2p %.2f  LA rms %.3f p2p %.2f  vx mean %.3f  (%d samples%s)\n",
              va.rms(), va.p2p(), la.rms(), la.p2p(), vx.mean(), va.n,
              done ? "" : "; WINDOW NOT COMPLETED: the rover did not get through");
  if (o_.terrain == "ditch") phases.print();
  std::printf("# the thesis's figures beside these: README.md (Table 4.15, section 4.2.4.2)\n");
  return done ? 0 : 1;
}

// A numeric option: its flag, where it goes and its accepted range (inclusive).
struct NumOption {
  const char* name;
  double* value;
  double lo, hi;
};

std::vector<NumOption> numeric_options(Options& o) {
  const double big = 1e12;
  return {{"--dt", &o.dt, 1e-6, 0.01},
          {"--speed", &o.speed, 0, 2},
          {"--ditch-length", &o.ditch_len, 0.01, 5},
          {"--duration", &o.duration, 0.01, 600},
          {"--tension", &o.tensioner_n, 0, 1e5},
          {"--track-kg", &o.track_kg, 0.01, 40},
          {"--tread", &o.tread_m, 0, 0.1},
          {"--bend", &o.bend_nm_rad, 0, big},
          {"--bend-damping", &o.bend_damping, 0, big},
          {"--bend-mode", &o.bend_mode, 1, 2},
          {"--friction", &o.friction, 0, 10},
          {"--sprocket-mu", &o.sprocket_mu, 0, 10},
          {"--contact-k", &o.contact_k, 0, big},
          {"--contact-c", &o.contact_c, 0, big},
          {"--wheel-k", &o.wheel_k, 0, big},
          {"--wheel-c", &o.wheel_c, 0, big},
          {"--idler-r", &o.idler_r, 0, 0.2},
          {"--idler-travel", &o.idler_travel, 0, 0.1},
          {"--pin-erp", &o.pin_erp, 0, 1},
          {"--pin-cfm", &o.pin_cfm, 0, 1e3},
          {"--drive-gain", &o.drive_gain, 0, 1e6},
          {"--sprocket-inertia", &o.sprocket_inertia, 0, 100}};
}

// A whole number in [lo, hi] (the whole of v: "12x" or "" is not one).
bool parse_int(const char* v, long lo, long hi, int* out) {
  char* end = nullptr;
  const long n = std::strtol(v, &end, 10);
  if (end == v || *end != '\0' || n < lo || n > hi) return false;
  *out = static_cast<int>(n);
  return true;
}

// One "--flag value" pair; false on an unknown flag or a value that is not a number in range.
bool parse_value(const std::string& a, const char* v, Options& o) {
  for (const NumOption& n : numeric_options(o)) {
    if (a != n.name) continue;
    char* end = nullptr;
    *n.value = std::strtod(v, &end);
    return end != v && *end == '\0' && *n.value >= n.lo && *n.value <= n.hi;  // NaN fails
  }
  if (a == "--geometry")
    o.geometry = v;
  else if (a == "--terrain")
    o.terrain = v;
  else if (a == "--csv")
    o.csv = v;
  else if (a == "--trace-every")
    return parse_int(v, 1, 100000, &o.trace_every);
  else if (a == "--iterations")
    return parse_int(v, 1, 10000, &o.iterations);
  else if (a == "--shoes")
    return parse_int(v, 8, 400, &o.shoes);
  else
    return false;
  return true;
}

bool parse(int argc, char** argv, Options& o) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--flat" || a == "--trace" || a == "--unlocked" || a == "--tow" || a == "--teeth") {
      if (a == "--tow") o.tow = true;
      if (a == "--teeth") o.teeth = true;
      if (a == "--flat") o.terrain = "flat";
      if (a == "--trace") o.trace = true;
      if (a == "--unlocked") o.locked = false;
      continue;
    }
    if (i + 1 >= argc || !parse_value(a, argv[i + 1], o)) return false;
    ++i;
  }
  const bool terrain = o.terrain == "ditch" || o.terrain == "flat" || o.terrain == "strips";
  return terrain && !o.geometry.empty();
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (!parse(argc, argv, o)) {
    std::fprintf(
        stderr,
        "usage: polibot-track-study --geometry polibot_geometry.yaml [--flat | --terrain "
        "ditch|flat|strips] [--unlocked] [--trace] "
        "[--csv F] [--dt S] [--iterations N] [--speed M_S] [--ditch-length M] "
        "[--duration S] [--tension N] [--track-kg KG] [--shoes N] [--tread M] "
        "[--bend NM_RAD] [--bend-damping NMS_RAD] [--friction MU] [--sprocket-mu MU] "
        "[--contact-k N_M] [--contact-c NS_M] [--wheel-k N_M] [--wheel-c NS_M] "
        "[--teeth] [--tow] [--drive-gain NMS_RAD] [--sprocket-inertia KGM2] "
        "[--idler-r M] [--idler-travel M] [--pin-erp ERP] [--pin-cfm CFM] [--trace-every N]\n");
    return 2;
  }
  try {
    TrackStudy study(o);
    return study.run();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "polibot-track-study: %s\n", e.what());
    return 2;
  }
}
