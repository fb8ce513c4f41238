// polibot-track-study: the LOCKED rover on a segmented track (issue 15 study; not installed).
//
// Question: does a track of discrete shoes (the thesis's multibody track: 56 segments per track,
// section 3.2.3 / Table 3.11) make the locked rover's ditch crossing as rough as Table 4.15
// (VA 0.799, LA 1.137 m/s^2 rms), where the simulator's equivalent belt gives 0.21 / 0.25?
//
// Model (one side, planar, x forward, z up; a straight run is symmetric, so one track carries
// half the vehicle): the locked hull carries W3..W6 as frictionless rims (the road wheels turn on
// bearings) at the geometry file's calibration pose; the sprocket W1 turns on a hinge at an
// imposed speed (as the thesis's ride runs, section 4.2.5.1) and drives the shoes by friction;
// the idler W2 sits on a slider pushed out by a constant force (the track tensioner between the
// FSA's two sliding bodies, section 3.2.3.2); the shoes are 8 mm bases with one 20 mm tread bar
// (section 3.2.1) on pin joints; --bend > 0 adds Table 3.11's bending stiffness as a Bullet
// spring (off by default: with it the chain creeps round the wheels by itself, see Options).
// Bullet does the bodies, joints and contacts; this file only builds them and measures the hull.
// It is a study: a half vehicle, locked only, and every contact a Bullet contact, not the
// simulator's terramechanics.
//
// Output: VA / LA rms and peak-to-peak of the hull CoG (world frame, 10 ms velocity differences
// at 100 Hz, as the simulator's IMU) over the validation's ditch window (from 95 % of the speed
// until W6 is 0.9 m past the far edge); with --flat the same window on flat ground.
// Exit status: 0 when the window was completed, 1 when the rover did not get through it, 2 on a
// usage error (or an unreadable geometry file).
#include <BulletDynamics/ConstraintSolver/btGeneric6DofSpring2Constraint.h>
#include <btBulletDynamicsCommon.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "polibot/sim/vehicle_geometry.hpp"

namespace {

using polibot::sim::VehicleGeometry;

struct Options {
  std::string geometry;      // the shared geometry file (onboard/suspension/params)
  double dt = 0.00025;       // s, the ride scenarios' step
  int iterations = 60;       // sequential-impulse iterations (a 56-link loop needs many)
  double speed = 0.1;        // m/s, Table 4.15
  double ditch_len = 0.4;    // m, sim/scenarios/ditch.yaml's choice
  double depth = 0.065;      // m, = r3 (section 4.2.5.2)
  bool flat = false;         // no ditch: the track's own excitation on flat ground
  double duration = 32.0;    // s, the longest a run may take
  double tensioner_n = 300;  // N, idler slider force (sets the track tension)
  double track_kg = 3.0;     // kg per track (sim param belt_mass_kg)
  int shoes = 56;            // section 3.2.3
  double tread_m = 0.02;     // tread bar height (section 3.2.1); 0: flat shoes
  // Pin bending stiffness; Table 3.11: 144.32 N mm/deg = 8.27 N m/rad. Off by default: with it
  // (a Bullet spring, and before that an explicit torque) the chain creeps round the wheels by
  // itself (the hull at -0.03 m/s with the sprocket held still), which is numerical.
  double bend_nm_rad = 0.0;
  double bend_damping = 0.0;  // N m s/rad; Table 3.11: 1.44 N mm s/deg = 0.083
  double friction = 0.9;      // shoe-ground, the thesis's mu_s (Bullet multiplies the bodies')
  double sprocket_mu = 5.0;   // sprocket-shoe: a stand-in for the teeth, high enough not to slip
  // Shoe-ground contact as a spring-damper inside the solver (0: a rigid contact). The thesis's
  // penalty contact (K 2e5 N/mm^2, e 2, c_max 2e3 N s/mm at 1 mm, Eqs. 4.6-4.7) at a shoe's
  // ~100 N: tangent stiffness 2 K delta ~ 9e6 N/m, damping ~3e3 N s/m.
  double contact_k = 9e6, contact_c = 3e3;
  double wheel_k = 0, wheel_c = 0;  // wheel-shoe contact spring-damper (0: rigid)
  bool trace = false;               // a state line every 0.1 s
  std::string csv;                  // 100 Hz window samples: t, vx, vz, ax, az, pitch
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
// run goes forward): outer tangent spans and the arcs between them.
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

class TrackStudy {
 public:
  explicit TrackStudy(const Options& o)
      : o_(o), g_(polibot::sim::load_vehicle_geometry(o.geometry)) {
    world_.setGravity(btVector3(0, 0, -9.81));
    world_.getSolverInfo().m_numIterations = o.iterations;
    // Split impulse at every depth: penetration recovery must not add momentum to 54 g shoes.
    world_.getSolverInfo().m_splitImpulse = 1;
    world_.getSolverInfo().m_splitImpulsePenetrationThreshold = 0.0;
    build_ground();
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
  void build_vehicle();
  void build_idler();
  void build_track();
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
  btRigidBody* sprocket_ = nullptr;
  btRigidBody* idler_ = nullptr;
  btHingeConstraint* drive_ = nullptr;
  btVector3 slide_;  // tensioner direction, world
  std::vector<btRigidBody*> shoe_;
  double pitch_ = 0;
  double edge0_ = 3.0, edge1_ = 3.4;  // ditch edges, m
};

TrackStudy::~TrackStudy() {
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
  if (o_.flat) {
    box(-5, 20, 0);
  } else {
    box(-5, edge0_, 0);
    box(edge0_, edge1_, -o_.depth);
    box(edge1_, 20, 0);
  }
}

// The locked hull (half the vehicle less its track) with W3..W6 as rims in a compound whose
// frame is the CoG, and the sprocket W1 on its driven hinge. The hull starts at the geometry
// file's calibration pitch and height; build_track() lifts it onto the shoes.
void TrackStudy::build_vehicle() {
  hull0_.setIdentity();
  hull0_.setRotation(btQuaternion(btVector3(0, 1, 0), g_.calibration_pitch_rad));
  hull0_.setOrigin(btVector3(1.92, 0, g_.calibration_z_a_m));  // A, as sim/scenarios/ditch.yaml
  auto* comp = new btCompoundShape();
  for (int i = 2; i < 6; ++i) {
    btTransform lt;
    lt.setIdentity();
    lt.setOrigin(btVector3(g_.wheel[i].x - g_.cog.x, 0, g_.wheel[i].z - g_.cog.z));
    auto* rim = new btSphereShape(g_.radius_m[i]);  // planar: a sphere is the wheel's circle
    shapes_.emplace_back(rim);
    comp->addChildShape(lt, rim);
  }
  btTransform cogT = hull0_;
  cogT.setOrigin(hull_point(g_.cog.x, g_.cog.z));
  const double m_hull = 0.5 * 97.0 - o_.track_kg;      // section 4.2.4.1, half, less the track
  const btVector3 inertia(1.0, 0.5 * 6.3 - 0.3, 1.0);  // Table 4.12 Iyy / 2 less the track's
  hull_ = add(comp, m_hull, cogT, kWheel, kShoe, 0.0, &inertia);
  btTransform spT = hull0_;
  spT.setOrigin(hull_point(g_.wheel[0].x, g_.wheel[0].z));
  sprocket_ = add(new btSphereShape(g_.radius_m[0]), 1.0, spT, kWheel, kShoe, o_.sprocket_mu);
  const btVector3 axis(0, 1, 0);
  drive_ = new btHingeConstraint(*hull_, *sprocket_,
                                 hull_->getCenterOfMassTransform().inverse() * spT.getOrigin(),
                                 btVector3(0, 0, 0), axis, axis);
  add_joint(drive_);
  build_idler();
  if (o_.wheel_k > 0)
    for (btRigidBody* b : {hull_, sprocket_, idler_})
      b->setContactStiffnessAndDamping(o_.wheel_k, o_.wheel_c);
}

// The idler W2 on a slider along W3 -> W2, +-30 mm (the tensioner).
void TrackStudy::build_idler() {
  btTransform idT = hull0_;
  idT.setOrigin(hull_point(g_.wheel[1].x, g_.wheel[1].z));
  idler_ = add(new btSphereShape(g_.radius_m[1]), 0.5, idT, kWheel, kShoe, 0.0);
  slide_ = idT.getOrigin() - hull_point(g_.wheel[2].x, g_.wheel[2].z);
  slide_.normalize();
  const btVector3 xw = slide_, yw(0, 1, 0), zw = xw.cross(yw);
  const btMatrix3x3 basis(xw.x(), yw.x(), zw.x(), xw.y(), yw.y(), zw.y(), xw.z(), yw.z(), zw.z());
  const btTransform fw(basis, idT.getOrigin());
  auto* sl =
      new btSliderConstraint(*hull_, *idler_, hull_->getCenterOfMassTransform().inverse() * fw,
                             idler_->getCenterOfMassTransform().inverse() * fw, true);
  sl->setLowerLinLimit(-0.03);
  sl->setUpperLinLimit(0.03);
  sl->setLowerAngLimit(0);
  sl->setUpperAngLimit(0);
  add_joint(sl);
}

void TrackStudy::build_track() {
  std::vector<Circle> circ;
  for (int i = 0; i < 6; ++i) {
    const btVector3 c = hull_point(g_.wheel[i].x, g_.wheel[i].z);
    circ.push_back({c.x(), c.z(), g_.radius_m[i]});
  }
  std::vector<btVector3> pin = pins_on_envelope(circ, o_.shoes, &pitch_);
  // The inflated rims lift the pins: move the vehicle so the lowest tread is 1 mm clear.
  double zmin = 1e9;
  for (const auto& p : pin) zmin = std::min(zmin, p.z());
  const btVector3 lift(0, 0, kShoeBase + o_.tread_m + 0.001 - zmin);
  for (auto& p : pin) p += lift;
  for (btRigidBody* b : {hull_, sprocket_, idler_}) {
    btTransform t = b->getCenterOfMassTransform();
    t.setOrigin(t.getOrigin() + lift);
    b->setCenterOfMassTransform(t);
    b->getMotionState()->setWorldTransform(t);
  }
  hull0_.setOrigin(hull0_.getOrigin() + lift);
  for (int i = 0; i < o_.shoes; ++i) add_shoe(pin[i], pin[(i + 1) % o_.shoes]);
  for (int i = 0; i < o_.shoes; ++i)
    add_pin(shoe_[i], shoe_[(i + 1) % o_.shoes], pin[(i + 1) % o_.shoes]);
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
  if (o_.bend_nm_rad <= 0) {
    const btVector3 axis(0, 1, 0);
    add_joint(new btHingeConstraint(*a, *b, a->getCenterOfMassTransform().inverse() * p,
                                    b->getCenterOfMassTransform().inverse() * p, axis, axis));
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

void TrackStudy::apply_forces(double v) {
  drive_->enableAngularMotor(true, -v / g_.radius_m[0], 1e3 * o_.dt);  // hinge sign: measured
  idler_->applyCentralForce(slide_ * o_.tensioner_n);
  hull_->applyForce(-slide_ * o_.tensioner_n,
                    idler_->getCenterOfMassPosition() - hull_->getCenterOfMassPosition());
}

void TrackStudy::trace_line(double t, const btVector3& vel, const btVector3& acc) const {
  double vb = 0, vt = 0;
  int nb = 0, nt = 0;
  for (auto* sh : shoe_) {
    const double z = sh->getCenterOfMassPosition().z();
    if (z < 0.04) vb += sh->getLinearVelocity().x(), ++nb;
    if (z > 0.35) vt += sh->getLinearVelocity().x(), ++nt;
  }
  std::printf(
      "%.2f x %.4f z %.4f pitch %.2f vx %.3f az %.2f ax %.2f shoes vx bottom %.3f top %.3f\n", t,
      hull_->getCenterOfMassPosition().x(), hull_->getCenterOfMassPosition().z(),
      pitch_of(hull_) * 57.2958, vel.x(), acc.z(), acc.x(), nb ? vb / nb : NAN, nt ? vt / nt : NAN);
}

int TrackStudy::run() {
  std::printf("# %d shoes, pitch %.1f mm, %.3f kg each, loop %.3f m (L_nom %.3f m), %s\n", o_.shoes,
              pitch_ * 1e3, o_.track_kg / o_.shoes, pitch_ * o_.shoes, g_.track_length_m,
              o_.flat ? "flat ground" : "ditch");
  const double settle = 2.0, ramp = 0.5;  // s at rest, s to the speed
  const int n_steps = static_cast<int>(std::lround(o_.duration / o_.dt));
  const int every = static_cast<int>(std::lround(0.01 / o_.dt));  // 100 Hz samples
  const btVector3 w6_local(g_.wheel[5].x - g_.cog.x, 0, g_.wheel[5].z - g_.cog.z);
  const double x_end = edge1_ + 0.9;  // W6 0.9 m past the far edge
  FILE* csv = o_.csv.empty() ? nullptr : std::fopen(o_.csv.c_str(), "w");
  btVector3 v_prev = hull_->getLinearVelocity();
  Stats va, la, vx;
  bool at_speed = false, done = false;
  for (int k = 0; k < n_steps && !done; ++k) {
    const double t = k * o_.dt;
    apply_forces(t < settle ? 0.0 : o_.speed * std::min(1.0, (t - settle) / ramp));
    world_.stepSimulation(o_.dt, 0, o_.dt);
    if ((k + 1) % every) continue;
    const btVector3 vel = hull_->getLinearVelocity();
    const btVector3 acc = (vel - v_prev) / 0.01;
    v_prev = vel;
    const double x_w6 = (hull_->getCenterOfMassTransform() * w6_local).x();
    at_speed = at_speed || (t > settle && vel.x() >= 0.95 * o_.speed);
    done = at_speed && x_w6 >= x_end;
    if (at_speed && !done) {
      va.add(acc.z());
      la.add(acc.x());
      vx.add(vel.x());
      if (csv)
        std::fprintf(csv, "%.3f %.5f %.5f %.4f %.4f %.4f\n", t + o_.dt, vel.x(), vel.z(), acc.x(),
                     acc.z(), pitch_of(hull_));
    }
    if (o_.trace && (k + 1) % (every * 10) == 0) trace_line(t + o_.dt, vel, acc);
  }
  if (csv) std::fclose(csv);
  std::printf("VA rms %.3f p2p %.2f  LA rms %.3f p2p %.2f  vx mean %.3f  (%d samples%s)\n",
              va.rms(), va.p2p(), la.rms(), la.p2p(), vx.mean(), va.n,
              done ? "" : "; WINDOW NOT COMPLETED: the rover did not get through");
  std::printf(
      "# Table 4.15 locked: VA 0.799 / 9.04, LA 1.137 / 14.69; the simulator's belt, "
      "locked: 0.212 / 0.253 rms\n");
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
          {"--friction", &o.friction, 0, 10},
          {"--sprocket-mu", &o.sprocket_mu, 0, 10},
          {"--contact-k", &o.contact_k, 0, big},
          {"--contact-c", &o.contact_c, 0, big},
          {"--wheel-k", &o.wheel_k, 0, big},
          {"--wheel-c", &o.wheel_c, 0, big}};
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
  else if (a == "--csv")
    o.csv = v;
  else if (a == "--iterations")
    o.iterations = std::atoi(v);
  else if (a == "--shoes")
    o.shoes = std::atoi(v);
  else
    return false;
  return true;
}

bool parse(int argc, char** argv, Options& o) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--flat" || a == "--trace") {
      (a == "--flat" ? o.flat : o.trace) = true;
      continue;
    }
    if (i + 1 >= argc || !parse_value(a, argv[i + 1], o)) return false;
    ++i;
  }
  return !o.geometry.empty() && o.shoes >= 8 && o.shoes <= 400 && o.iterations > 0 &&
         o.iterations <= 10000;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (!parse(argc, argv, o)) {
    std::fprintf(stderr,
                 "usage: polibot-track-study --geometry polibot_geometry.yaml [--flat] [--trace] "
                 "[--csv F] [--dt S] [--iterations N] [--speed M_S] [--ditch-length M] "
                 "[--duration S] [--tension N] [--track-kg KG] [--shoes N] [--tread M] "
                 "[--bend NM_RAD] [--bend-damping NMS_RAD] [--friction MU] [--sprocket-mu MU] "
                 "[--contact-k N_M] [--contact-c NS_M] [--wheel-k N_M] [--wheel-c NS_M]\n");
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
