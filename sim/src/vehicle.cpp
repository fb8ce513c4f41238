// Polibot vehicle model. See vehicle.hpp for the contract.
//
// Why an equivalent track instead of discrete shoes: the thesis' Adams model uses 56 segments per
// track joined by 6x6 Timoshenko force fields (Table 3.11, 32 400 N/mm longitudinal stiffness);
// in Bullet 56 hinged shoes per track run at RTF ~0.7 (issue 3), far below the RTF >= 20 goal, and
// the stiff segment coupling needs a sub-millisecond step. What the shoes contribute to the ride
// and to the proprioceptive signals is (1) a nearly inextensible loop whose tension loads the
// swing arms (thesis Eq. 3.34 / 3.36: T1, T2 act on FSA, RSA and the bogie), (2) a contact patch
// that bridges the gaps between road wheels and wraps the idler for obstacle attack, and (3) a
// single surface speed r*omega imposed by the sprocket, so that every ground force ends up as
// sprocket torque. The envelope belt below reproduces exactly these three effects with one
// degree of freedom per side and costs a few microseconds per step; what it omits is shoe-scale
// vibration (26 mm pitch polygon effect) and belt sag dynamics.
#include "polibot/sim/vehicle.hpp"

#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace polibot::sim {
namespace {

enum Arm { kFsa = 0, kBfa = 1, kBra = 2, kRsa = 3 };
constexpr int kNoBody = -1;  // hull
// Restitution of the hinge limits. Bullet's relaxationFactor is the bounce of a hinge limit
// (btHingeConstraint: the limit row targets -relaxation * incoming angular velocity, scaled by the
// bias factor, i.e. restitution 0.3 with the former 1.0). The arm travel stops are the shock
// absorbers' top-out / bump stops (elastomer pads in a hydraulic damper) and the locked mode is a
// pinned joint: neither returns the impact energy, so 0 (inelastic stop).
constexpr double kStopRestitution = 0.0;

struct V2 {
  double x = 0, z = 0;
};
inline V2 operator+(V2 a, V2 b) { return {a.x + b.x, a.z + b.z}; }
inline V2 operator-(V2 a, V2 b) { return {a.x - b.x, a.z - b.z}; }
inline V2 operator*(V2 a, double s) { return {a.x * s, a.z * s}; }
inline double dot(V2 a, V2 b) { return a.x * b.x + a.z * b.z; }
inline double cross(V2 a, V2 b) { return a.x * b.z - a.z * b.x; }
inline double norm(V2 a) { return std::sqrt(dot(a, a)); }
V2 rot_y(V2 p, V2 pivot, double phi) {
  // Rotation about +y (x forward, y left, z up): x' = x cos + z sin, z' = -x sin + z cos.
  const V2 q = p - pivot;
  return pivot +
         V2{q.x * std::cos(phi) + q.z * std::sin(phi), -q.x * std::sin(phi) + q.z * std::cos(phi)};
}

// Belt envelope of up to 6 circles traversed clockwise (side view, x forward, z up).
struct Belt {
  int n = 0;
  int idx[6] = {};
  V2 normal[6];           // outward normal of span k (from idx[k] to idx[k+1])
  V2 p_from[6], p_to[6];  // tangent points of span k
  V2 dir[6];              // unit direction of span k
  double span_len[6] = {};
  double wrap[6] = {};  // wrap angle at idx[k]
  double length = 0.0;
};

void belt_spans(Belt& b, const V2* c, const double* r) {
  for (int k = 0; k < b.n; ++k) {
    const int a = b.idx[k], e = b.idx[(k + 1) % b.n];
    const V2 d = c[e] - c[a];
    const double dist = std::max(1e-9, norm(d));
    const V2 u = d * (1.0 / dist);
    const V2 nl{-u.z, u.x};
    const double sg = std::clamp((r[a] - r[e]) / dist, -0.999, 0.999);
    const double cg = std::sqrt(1.0 - sg * sg);
    const V2 nn = nl * cg + u * sg;
    b.normal[k] = nn;
    b.p_from[k] = c[a] + nn * r[a];
    b.p_to[k] = c[e] + nn * r[e];
    b.span_len[k] = std::sqrt(std::max(0.0, dist * dist - (r[a] - r[e]) * (r[a] - r[e])));
    const V2 sd = b.p_to[k] - b.p_from[k];
    const double sl = std::max(1e-9, norm(sd));
    b.dir[k] = sd * (1.0 / sl);
  }
  b.length = 0.0;
  for (int k = 0; k < b.n; ++k) {
    const V2 nin = b.normal[(k + b.n - 1) % b.n], nout = b.normal[k];
    b.wrap[k] = -std::atan2(cross(nin, nout), dot(nin, nout));
    b.length += b.span_len[k] + r[b.idx[k]] * std::max(0.0, b.wrap[k]);
  }
}

void compute_belt(Belt& b, const V2* c, const double* r) {
  b.n = 6;
  for (int i = 0; i < 6; ++i) b.idx[i] = i;
  for (int iter = 0; iter < 3; ++iter) {
    belt_spans(b, c, r);
    // A middle road wheel that the envelope does not wrap (pushed up inside the loop) leaves it.
    int worst = -1;
    double worst_wrap = -1e-9;
    for (int k = 0; k < b.n; ++k) {
      const int w = b.idx[k];
      if (w >= 2 && w <= 5 && b.wrap[k] < worst_wrap) {
        worst_wrap = b.wrap[k];
        worst = k;
      }
    }
    if (worst < 0) return;
    for (int k = worst; k + 1 < b.n; ++k) b.idx[k] = b.idx[k + 1];
    --b.n;
  }
  belt_spans(b, c, r);
}

// Smooth friction coefficient vs slip speed (Adams STEP-like): 0 -> mu_s over [0, v_s] with zero
// slope at v_s, then mu_s -> mu_d over [v_s, v_f].
double friction_mu(double v, const MaterialProps& m) {
  if (v < m.v_stiction_m_s) {
    const double u = v / m.v_stiction_m_s;
    return m.mu_static * u * (2.0 - u);
  }
  if (v < m.v_friction_m_s) {
    const double u = (v - m.v_stiction_m_s) / (m.v_friction_m_s - m.v_stiction_m_s);
    return m.mu_static + (m.mu_dynamic - m.mu_static) * u * u * (3.0 - 2.0 * u);
  }
  return m.mu_dynamic;
}

btVector3 bt(double x, double y, double z) { return btVector3(x, y, z); }

// Elastic normal load of a wheel's arc contact of depth delta, N: Bekker n = 1 pressure
// integrated over the chord, (4/3) sqrt(2 r) b k delta^1.5 (modulus = b k).
double arc_elastic_load(const MaterialProps& mp, double r, double delta) {
  return mp.modulus_n_m2 * (4.0 / 3.0) * std::sqrt(2.0 * r) * delta * std::sqrt(delta);
}

}  // namespace

struct Vehicle::Impl {
  btDefaultCollisionConfiguration* config = nullptr;
  btCollisionDispatcher* dispatcher = nullptr;
  btBroadphaseInterface* broadphase = nullptr;
  btSequentialImpulseConstraintSolver* solver = nullptr;
  btDiscreteDynamicsWorld* world = nullptr;
  btCollisionShape* shape = nullptr;
  btRigidBody* hull = nullptr;
  btRigidBody* arm[2][4] = {};
  btHingeConstraint* hinge[2][4] = {};  // D: hull-FSA, F: hull-BFA, F: BFA-BRA, E: hull-RSA
  btVector3 hull_com_v;                 // hull CoM in the vehicle frame (origin A)
  btVector3 arm_com_v[2][4];            // arm CoMs in the vehicle frame at construction
  btVector3 pivot_local[2][4];          // hull pivot of each arm (D, F, F, E) from the hull CoM
  double arm_inertia_pivot[4] = {};     // arm inertia about its hull pivot, kg m^2
  // Per side: wheel carrier (-1 hull, else Arm) and wheel-centre offset from the carrier CoM.
  int wheel_body[6] = {kNoBody, kFsa, kFsa, kBfa, kBra, kRsa};
  btVector3 wheel_local[2][6];
  // Springs: S1 (J on BFA, H on BRA), S2 (C on hull, L on RSA), S3 (B on hull, N on FSA).
  int spring_body[3][2] = {{kBfa, kBra}, {kNoBody, kRsa}, {kNoBody, kFsa}};
  btVector3 spring_local[2][3][2];
  double spring_preload[3] = {};
  double omega[2] = {};        // sprocket speed, rad/s
  double bristle[2][2] = {};   // lateral stiction bristle deflection, front/rear half, m
  double motor_angle[2] = {};  // motor shaft angle, rad
  double belt_inertia = 0.0;   // reflected to the sprocket, kg m^2
  double pretension = 0.0;
  // Belt lengthening by the terrain pushing the spans off their chords (taut-string spans),
  // summed over the spans in one step and used by the next step's tension, m.
  double span_detour_m[2] = {};
  // Load-dependent belt wrap (belt_wrap_from_load): per side and wheel, the sine of the angle the
  // belt may wrap a corner under the wheel, q = N / (sides T): low-passed and used by the next
  // step (belt_wrap_time_s > 0) or this step's solution (0; kept for the truth / debugging).
  double wrap_q[2][6] = {};
  // scratch (fixed size)
  Belt belt[2];

  btRigidBody* body(int s, int b) const { return b == kNoBody ? hull : arm[s][b]; }
  btVector3 world_point(int s, int b, const btVector3& local) const {
    return body(s, b)->getCenterOfMassTransform() * local;
  }
  btVector3 velocity_at(int s, int b, const btVector3& wp) const {
    btRigidBody* rb = body(s, b);
    return rb->getVelocityInLocalPoint(wp - rb->getCenterOfMassPosition());
  }
  void force_at(int s, int b, const btVector3& f, const btVector3& wp) {
    btRigidBody* rb = body(s, b);
    rb->applyForce(f, wp - rb->getCenterOfMassPosition());
  }
};

Vehicle::Vehicle(const VehicleModelParams& params, const VehicleGeometry& geometry,
                 const Terrain& terrain, const Pose3& start)
    : p_(params), geo_(geometry), terrain_(terrain), impl_(std::make_unique<Impl>()) {
  if (p_.total_mass_kg <= 0 || p_.sprocket_radius_m <= 0 || p_.wheel_samples < 4 ||
      p_.wheel_samples > 64 || p_.span_samples < 2 || p_.span_samples > 64)
    throw std::runtime_error("vehicle params: invalid mass, sprocket radius or sample counts");
  build(start);
}

Vehicle::~Vehicle() {
  Impl& m = *impl_;
  if (m.world) {
    for (int s = 0; s < 2; ++s)
      for (int a = 0; a < 4; ++a) {
        m.world->removeConstraint(m.hinge[s][a]);
        delete m.hinge[s][a];
      }
    for (int s = 0; s < 2; ++s)
      for (int a = 0; a < 4; ++a) {
        m.world->removeRigidBody(m.arm[s][a]);
        delete m.arm[s][a];
      }
    m.world->removeRigidBody(m.hull);
    delete m.hull;
  }
  delete m.world;
  delete m.solver;
  delete m.broadphase;
  delete m.dispatcher;
  delete m.config;
  delete m.shape;
}

void Vehicle::build(const Pose3& start) {
  Impl& m = *impl_;
  m.config = new btDefaultCollisionConfiguration();
  m.dispatcher = new btCollisionDispatcher(m.config);
  m.broadphase = new btDbvtBroadphase();
  m.solver = new btSequentialImpulseConstraintSolver();
  m.world = new btDiscreteDynamicsWorld(m.dispatcher, m.broadphase, m.solver, m.config);
  m.world->setGravity(bt(0, 0, -p_.gravity_m_s2));
  m.world->getSolverInfo().m_numIterations = p_.solver_iterations;
  m.world->getDispatchInfo().m_deterministicOverlappingPairs = true;
  // Bodies never collide in Bullet: ground contact is the terramechanics below.
  m.shape = new btSphereShape(0.05);

  const double half_gauge = 0.5 * geo_.track_gauge_m;
  auto v3 = [&](Point2 p, int s) { return bt(p.x, s == 0 ? half_gauge : -half_gauge, p.z); };

  double I[3];
  mass_properties(I);

  // Initial placement: A above the terrain at the calibration height, calibration pitch.
  const double z0 = terrain_.height(start.x, start.y) + geo_.calibration_z_a_m + 0.005;
  btTransform vehicle_to_world;
  vehicle_to_world.setIdentity();
  btQuaternion q_yaw(bt(0, 0, 1), start.yaw);
  btQuaternion q_pitch(bt(0, 1, 0), geo_.calibration_pitch_rad);  // thesis theta > 0: nose down
  vehicle_to_world.setRotation(q_yaw * q_pitch);
  vehicle_to_world.setOrigin(bt(start.x, start.y, z0));

  auto make_body = [&](double mass, const btVector3& inertia, const btVector3& com_v) {
    btTransform t;
    t.setIdentity();
    t.setRotation(vehicle_to_world.getRotation());
    t.setOrigin(vehicle_to_world * com_v);
    btRigidBody::btRigidBodyConstructionInfo info(mass, nullptr, m.shape, inertia);
    info.m_startWorldTransform = t;
    info.m_linearDamping = 0.0;
    info.m_angularDamping = 0.0;
    auto* b = new btRigidBody(info);
    b->setActivationState(DISABLE_DEACTIVATION);
    m.world->addRigidBody(b, 0, 0);
    return b;
  };
  m.hull = make_body(hull_mass_, bt(I[0], I[1], I[2]), m.hull_com_v);
  for (int s = 0; s < 2; ++s)
    for (int a = 0; a < 4; ++a) {
      const double ma = p_.arm_mass_kg[a];
      const double ia = ma * p_.arm_gyration_m * p_.arm_gyration_m;
      m.arm[s][a] = make_body(ma, bt(ia, ia, ia), m.arm_com_v[s][a]);
    }

  // Wheel centres and spring points relative to their carriers' CoMs.
  for (int s = 0; s < 2; ++s) {
    for (int w = 0; w < 6; ++w) {
      const btVector3 com =
          m.wheel_body[w] == kNoBody ? m.hull_com_v : m.arm_com_v[s][m.wheel_body[w]];
      m.wheel_local[s][w] = v3(geo_.wheel[w], s) - com;
    }
    const Point2 pts[3][2] = {{geo_.j, geo_.h}, {geo_.c, geo_.l}, {geo_.b, geo_.n}};
    for (int k = 0; k < 3; ++k)
      for (int e = 0; e < 2; ++e) {
        const int b = m.spring_body[k][e];
        const btVector3 com = b == kNoBody ? m.hull_com_v : m.arm_com_v[s][b];
        m.spring_local[s][k][e] = v3(pts[k][e], s) - com;
      }
  }
  for (int s = 0; s < 2; ++s) {
    const Point2 piv[4] = {geo_.hinge_d, geo_.hinge_f, geo_.hinge_f, geo_.hinge_e};
    for (int a = 0; a < 4; ++a) m.pivot_local[s][a] = v3(piv[a], s) - m.hull_com_v;
  }
  for (int a = 0; a < 4; ++a) {
    const Point2 piv[4] = {geo_.hinge_d, geo_.hinge_f, geo_.hinge_f, geo_.hinge_e};
    const btVector3 d = m.arm_com_v[0][a] - v3(piv[a], 0);
    m.arm_inertia_pivot[a] =
        p_.arm_mass_kg[a] * (d.x() * d.x() + d.z() * d.z() + p_.arm_gyration_m * p_.arm_gyration_m);
  }
  for (int k = 0; k < 3; ++k)
    m.spring_preload[k] =
        p_.spring_preload_n[k] >= 0 ? p_.spring_preload_n[k] : geo_.spring[k].preload_n;
  m.pretension = p_.belt_pretension_n >= 0 ? p_.belt_pretension_n : geo_.pretension_n;

  build_hinges();
  const MotorParams& mp = p_.motor;
  m.belt_inertia = mp.rotor_inertia_kg_m2 * mp.gear_ratio * mp.gear_ratio +
                   p_.belt_mass_kg * p_.sprocket_radius_m * p_.sprocket_radius_m;
}

// Arm and hull CoMs, hull mass and inertia such that the assembled vehicle has the stated mass,
// CoG and inertia; I: hull principal inertia (kg m^2).
void Vehicle::mass_properties(double I[3]) {
  Impl& m = *impl_;
  const double half_gauge = 0.5 * geo_.track_gauge_m;
  auto v3 = [&](Point2 p, int s) { return bt(p.x, s == 0 ? half_gauge : -half_gauge, p.z); };
  // Arm CoMs: mean of the hinge and the wheel centres it carries (arms are short links).
  double arm_total = 0.0;
  for (int a = 0; a < 4; ++a) arm_total += 2.0 * p_.arm_mass_kg[a];
  hull_mass_ = p_.total_mass_kg - arm_total;
  if (hull_mass_ < 0.5 * p_.total_mass_kg)
    throw std::runtime_error("vehicle params: arm masses too large");
  for (int s = 0; s < 2; ++s) {
    m.arm_com_v[s][kFsa] =
        (v3(geo_.hinge_d, s) + v3(geo_.wheel[1], s) + v3(geo_.wheel[2], s)) / 3.0;
    m.arm_com_v[s][kBfa] = (v3(geo_.hinge_f, s) + 2.0 * v3(geo_.wheel[3], s)) / 3.0;
    m.arm_com_v[s][kBra] = (v3(geo_.hinge_f, s) + 2.0 * v3(geo_.wheel[4], s)) / 3.0;
    m.arm_com_v[s][kRsa] = (v3(geo_.hinge_e, s) + 2.0 * v3(geo_.wheel[5], s)) / 3.0;
  }
  // Hull CoM such that the whole vehicle's CoG is the stated one (Tables 4.6 / 4.11).
  btVector3 cog_total = bt(geo_.cog.x, 0.0, geo_.cog.z);
  btVector3 moment = cog_total * p_.total_mass_kg;
  for (int s = 0; s < 2; ++s)
    for (int a = 0; a < 4; ++a) moment -= m.arm_com_v[s][a] * p_.arm_mass_kg[a];
  m.hull_com_v = moment / hull_mass_;
  // Hull inertia: Table 4.12 (whole vehicle about its CoG) minus the arms' share (point masses +
  // own gyration), so the assembled vehicle has the stated inertia.
  I[0] = p_.inertia_kg_m2[0];
  I[1] = p_.inertia_kg_m2[1];
  I[2] = p_.inertia_kg_m2[2];
  for (int s = 0; s < 2; ++s)
    for (int a = 0; a < 4; ++a) {
      const btVector3 d = m.arm_com_v[s][a] - cog_total;
      const double ma = p_.arm_mass_kg[a], g2 = p_.arm_gyration_m * p_.arm_gyration_m;
      I[0] -= ma * (d.y() * d.y() + d.z() * d.z() + g2);
      I[1] -= ma * (d.x() * d.x() + d.z() * d.z() + g2);
      I[2] -= ma * (d.x() * d.x() + d.y() * d.y() + g2);
    }
  {
    const btVector3 d = m.hull_com_v - cog_total;
    I[0] -= hull_mass_ * (d.y() * d.y() + d.z() * d.z());
    I[1] -= hull_mass_ * (d.x() * d.x() + d.z() * d.z());
    I[2] -= hull_mass_ * (d.x() * d.x() + d.y() * d.y());
  }
  for (int k = 0; k < 3; ++k) I[k] = std::max(I[k], 0.3);
}

// The 8 suspension hinges (D, F, F, E per side) with their travel limits from the springs.
void Vehicle::build_hinges() {
  Impl& m = *impl_;
  const double half_gauge = 0.5 * geo_.track_gauge_m;
  auto v3 = [&](Point2 p, int s) { return bt(p.x, s == 0 ? half_gauge : -half_gauge, p.z); };
  // Hinges along the vehicle y axis. Frame z -> body y; identical world frames -> angle 0 now.
  const btQuaternion z_to_y(bt(1, 0, 0), -M_PI / 2);
  auto hinge = [&](btRigidBody* a, const btVector3& a_com, btRigidBody* b, const btVector3& b_com,
                   const btVector3& pivot_v) {
    btTransform fa, fb;
    fa.setIdentity();
    fa.setRotation(z_to_y);
    fa.setOrigin(pivot_v - a_com);
    fb.setIdentity();
    fb.setRotation(z_to_y);
    fb.setOrigin(pivot_v - b_com);
    auto* h = new btHingeConstraint(*a, *b, fa, fb);
    m.world->addConstraint(h, true);
    return h;
  };
  // Limit angles from the springs: the full-extension stop (L = L_max, Eq. 3.38 rigid below
  // preload) and a bump stop (L = L_max - stroke). phi rotates the child about the hinge.
  auto limits = [&](V2 fixed_pt, V2 moving_pt, V2 pivot, const SpringGeometry& sg, double* lo,
                    double* hi) {
    auto len = [&](double phi) { return norm(rot_y(moving_pt, pivot, phi) - fixed_pt); };
    const double l0 = len(0.0);
    const double l_ext = sg.l_max_m, l_bump = sg.l_max_m * p_.spring_min_length_fraction;
    const double dir = len(1e-4) > l0 ? 1.0 : -1.0;  // direction of extension
    auto solve = [&](double target, double sgn) {
      double a = 0.0, b = 0.0;
      for (int i = 1; i <= 200; ++i) {  // march to bracket, then bisect
        b = sgn * 0.005 * i;
        if ((len(b) - target) * (len(a) - target) <= 0.0) break;
        a = b;
      }
      for (int i = 0; i < 60; ++i) {
        const double mid = 0.5 * (a + b);
        if ((len(mid) - target) * (len(a) - target) <= 0.0)
          b = mid;
        else
          a = mid;
      }
      return 0.5 * (a + b);
    };
    const double phi_ext = l0 < l_ext ? solve(l_ext, dir) : 0.0;
    const double phi_bump = solve(l_bump, -dir);
    // Mechanical travel stops of the arm (not stated in the thesis): +-max_arm_travel around
    // the calibration pose, inside the spring's own full-extension / bump limits.
    // Bullet's hinge angle (frame z = body y) is measured opposite to rot_y: negate.
    *lo = std::max(-std::max(phi_ext, phi_bump), -p_.max_arm_travel_rad);
    *hi = std::min(-std::min(phi_ext, phi_bump), p_.max_arm_travel_rad);
  };
  auto p2 = [](Point2 p) { return V2{p.x, p.z}; };
  for (int s = 0; s < 2; ++s) {
    m.hinge[s][kFsa] =
        hinge(m.hull, m.hull_com_v, m.arm[s][kFsa], m.arm_com_v[s][kFsa], v3(geo_.hinge_d, s));
    m.hinge[s][kBfa] =
        hinge(m.hull, m.hull_com_v, m.arm[s][kBfa], m.arm_com_v[s][kBfa], v3(geo_.hinge_f, s));
    m.hinge[s][kBra] = hinge(m.arm[s][kBfa], m.arm_com_v[s][kBfa], m.arm[s][kBra],
                             m.arm_com_v[s][kBra], v3(geo_.hinge_f, s));
    m.hinge[s][kRsa] =
        hinge(m.hull, m.hull_com_v, m.arm[s][kRsa], m.arm_com_v[s][kRsa], v3(geo_.hinge_e, s));
    double lo, hi;
    limits(p2(geo_.b), p2(geo_.n), p2(geo_.hinge_d), geo_.spring[2], &lo, &hi);
    m.hinge[s][kFsa]->setLimit(lo, hi, 0.9, 0.3, kStopRestitution);
    limits(p2(geo_.c), p2(geo_.l), p2(geo_.hinge_e), geo_.spring[1], &lo, &hi);
    m.hinge[s][kRsa]->setLimit(lo, hi, 0.9, 0.3, kStopRestitution);
    limits(p2(geo_.j), p2(geo_.h), p2(geo_.hinge_f), geo_.spring[0], &lo, &hi);
    m.hinge[s][kBra]->setLimit(lo, hi, 0.9, 0.3, kStopRestitution);
    m.hinge[s][kBfa]->setLimit(-p_.max_arm_travel_rad, p_.max_arm_travel_rad, 0.9, 0.3,
                               kStopRestitution);  // bogie rocking
  }
}

void Vehicle::lock_suspension() {
  Impl& m = *impl_;
  for (int s = 0; s < 2; ++s)
    for (int a = 0; a < 4; ++a) {
      const double phi = m.hinge[s][a]->getHingeAngle();
      m.hinge[s][a]->setLimit(phi, phi, 0.9, 0.3, kStopRestitution);
    }
  locked_ = true;
}

void Vehicle::impose_sprocket_speed(const double omega_rad_s[2]) {
  imposed_drive_ = true;
  for (int s = 0; s < 2; ++s)
    imposed_omega_[s] = std::isfinite(omega_rad_s[s]) ? omega_rad_s[s] : 0.0;
}

void Vehicle::step(double dt, const double duty[2], double bus_voltage_v) {
  battery_current_a_ = 0.0;
  for (int s = 0; s < 2; ++s) side_forces(s, dt, duty, bus_voltage_v);
  impl_->world->stepSimulation(dt, 0, dt);
  time_s_ += dt;
}

// ---- one side's force pass, in named phases (issue 17: side_forces was one 355-line function).
// The phases run in this order and apply their forces in this order (the floating-point sums in
// Bullet are order-dependent; the order is part of the deterministic contract).
struct Vehicle::SidePass {
  Vehicle& v;
  Impl& m;
  SideTruth& tr;
  const int s;
  const double dt;
  btVector3 ex, ez, es, zw, a_world;  // hull x / z, heading, world up, point A
  btVector3 wc[6];                    // wheel centres, world
  V2 c2[6];                           // wheel centres in the side plane (hull x, z from A)
  const double* r;                    // wheel radii
  Belt& belt;
  double t_base = 0.0;         // slack-side belt tension, N
  double vb = 0.0;             // belt surface speed relative to the hull, m/s
  double sum_ft = 0.0;         // along-track ground force on the belt (forward > 0), N
  double sum_slope = 0.0;      // d(sum_ft)/d(vb), N s/m (for the semi-implicit belt update)
  double sum_rr = 0.0;         // rolling-resistance normal-load weighted sum, N
  double wheel_n[6] = {};      // normal load attributed to each wheel, N
  double wheel_delta[6] = {};  // contact penetration of each wheel's arc, m (0: no contact)
  double arc_n[6] = {};        // normal load of each wheel's own arc contact (no span share), N
  double sink_sum = 0.0;
  int sink_cnt = 0;
  int contacts = 0;
  btVector3 w3_force{0, 0, 0};  // external force on the W3 wheel (load cell)
  int mat_votes[kMaterialCount] = {};
  double lat_force[2] = {};   // lateral friction on the front / rear half of the track, N
  double long_force[2] = {};  // along-track friction on the front / rear half of the track, N
  // Implicit arm coupling (see implicit_arms()): stiffness K and damping C of the force elements
  // acting on the 4 arms, in the arms' absolute angles about their hull pivots (N m / rad).
  bool implicit = false;
  btVector3 yh, pivot[4];  // hinge axis (hull y) and pivots, world
  double K[4][4] = {}, C[4][4] = {};
  double tau_arm[4] = {};

  SidePass(Vehicle& vehicle, int side, double step);
  // g[a] += n . (y x (p - pivot_a)) for a point p of body b (generalised direction of a force n).
  void jac(int b, const btVector3& p, const btVector3& n, double g[4]) const {
    if (b != kNoBody) g[b] += n.dot(yh.cross(p - pivot[b]));
  }
  void add_element(double k, double c, const double g[4]) {
    if (!implicit) return;
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) {
        K[i][j] += k * g[i] * g[j];
        C[i][j] += c * g[i] * g[j];
      }
  }
  void implicit_arms();
  btVector3 to_world(V2 p) const { return ex * p.x + ez * p.z; }  // side plane -> world direction
  double carrier_mass(int b) const { return b == kNoBody ? v.hull_mass_ : v.p_.arm_mass_kg[b]; }
  // Largest contact damping on a body (N s/m): the explicit stability cap 0.4 m / dt of a free
  // arm (legacy explicit mode); none when the arms are coupled implicitly or locked (the carrier
  // is then the whole rigid vehicle, for which 0.4 m / dt is far above any material damping).
  // Measured 2026-12-24: with the arm's cap a locked 1 ms run was 17 % off the converged bump BA
  // and 22 % off the ditch VA; without it within 7 % (sim/README.md "At the converged step").
  double damping_cap(int b) const {
    return v.p_.implicit_arms || v.locked_ ? 1e30 : 0.4 * carrier_mass(b) / dt;
  }
  void friction(const btVector3& vel, const btVector3& n3, const btVector3& t3, double fn,
                const MaterialProps& mp, const btVector3& point);
  void belt_tension();
  double sprocket_polygon() const;
  double shoe_chordal(int w) const;
  void arc_geometry(int w, double q, double& delta, double& ns, double& nz) const;
  double wrap_solve(int w, double& delta, double& ns, double& nz) const;
  void arc_contact(int w);
  void span_contact(int k);
  // A span point q at fraction t from wheel wa to wb: its velocity (interpolated between the two
  // wheels), the span damping per metre (wheel damping / 0.3 m under both wheels' explicit-
  // stability cap), and a normal force fn there shared by the two wheels (with the friction and
  // bookkeeping of a contact).
  btVector3 span_velocity(int wa, int wb, const btVector3& q, double t) const;
  double span_damping(const MaterialProps& mp, int wa, int wb, double span_len) const;
  void span_load(int wa, int wb, double t, const btVector3& q, const btVector3& vq,
                 const btVector3& n3, const btVector3& t3, double fn, int8_t mat,
                 const MaterialProps& mp);
  void span_taut(int k, int wa, int wb, const btVector3& p0, const btVector3& p1,
                 const btVector3& t3, const btVector3& n3, double down, double s0, double s1,
                 const double* node, int nn, double along);
  void lateral_bristles();
  void belt_forces();
  void springs();
  void drive(const double duty[2], double vbus);
  void truth();
  void wrap_update();
};

Vehicle::SidePass::SidePass(Vehicle& vehicle, int side, double step)
    : v(vehicle),
      m(*vehicle.impl_),
      tr(vehicle.side_[side]),
      s(side),
      dt(step),
      r(vehicle.geo_.radius_m),
      belt(vehicle.impl_->belt[side]) {
  const btTransform& hull_t = m.hull->getCenterOfMassTransform();
  const btMatrix3x3& R = hull_t.getBasis();
  ex = R.getColumn(0);
  ez = R.getColumn(2);
  a_world = hull_t * (-m.hull_com_v);  // vehicle-frame origin (A) in world
  // Heading in the horizontal plane (contact sampling direction).
  es = btVector3(ex.x(), ex.y(), 0.0);
  if (es.length2() < 1e-12) es = bt(1, 0, 0);
  es.normalize();
  zw = bt(0, 0, 1);
  for (int w = 0; w < 6; ++w) {
    wc[w] = m.world_point(s, m.wheel_body[w], m.wheel_local[s][w]);
    const btVector3 d = wc[w] - a_world;
    c2[w] = V2{d.dot(ex), d.dot(ez)};
  }
  vb = v.p_.sprocket_radius_m * m.omega[s] * sprocket_polygon();
  implicit = v.p_.implicit_arms && !v.locked_;
  yh = R.getColumn(1);
  for (int a = 0; a < 4; ++a) pivot[a] = hull_t * m.pivot_local[s][a];
}

void Vehicle::SidePass::friction(const btVector3& vel, const btVector3& n3, const btVector3& t3,
                                 double fn, const MaterialProps& mp, const btVector3& point) {
  const double vt = vel.dot(t3) - vb;
  const btVector3 lat = n3.cross(t3);
  const double vl = vel.dot(lat);
  const double sp = std::sqrt(vt * vt + vl * vl);
  double ratio;  // mu / |v|, finite at 0
  if (sp < 1e-9)
    ratio = 2.0 * mp.mu_static / mp.v_stiction_m_s;
  else
    ratio = friction_mu(sp, mp) / sp;
  const double ft = -ratio * fn * vt;
  const double fl = -ratio * fn * vl;
  // Lateral friction reaches the hull through the wheel flanges and arms, the along-track part
  // through the belt (below): both are applied at the contact point on the hull.
  m.force_at(s, kNoBody, t3 * ft + lat * fl, point);
  const int half = (point - wc[0]).dot(es) > 0.5 * (wc[2] + wc[5] - 2.0 * wc[0]).dot(es) ? 0 : 1;
  lat_force[half] += fl;
  long_force[half] += ft;
  sum_ft += ft;
  sum_slope += fn * 2.0 * mp.mu_static / mp.v_stiction_m_s;
  sum_rr += mp.rolling_resistance * fn;
}

// Shoe-pitch excitation (issue 15 item 2): the real track is a chain of shoes of pitch p (26 mm
// bushing pitch, section 3.2.1), which the equivalent belt otherwise smooths away. Two effects of
// a chain on round wheels (chordal / polygonal action), both cheap closed forms of the belt phase
// (belt travel = sprocket angle x r_s, from the motor angle):
//  - at the 17-tooth sprocket the belt leaves the pitch polygon: its speed is r_s omega cos(psi),
//    psi sweeping [-pi/z, pi/z] once per tooth (1.7 % ripple at z omega / 2 pi), normalised to the
//    mean so the average belt speed stays r_s omega;
//  - at the ends of the ground run (W3 and W6, where the belt wraps down onto / up from the ground)
//    the wheel rolls over the shoe polygon wrapped on it: its centre height over the ground is
//    R cos(psi), psi sweeping [-p/2R, p/2R] once per shoe (R = wheel radius + belt base), with a
//    velocity jump at every shoe (the tread impact of each new shoe landing on hard ground). The
//    deviation from the mean is added to the contact depth there, so the static pose is unchanged.
double Vehicle::SidePass::sprocket_polygon() const {
  const int z = v.p_.sprocket_teeth;
  if (z < 3 || v.p_.shoe_pitch_m <= 0.0) return 1.0;
  const double theta = m.motor_angle[s] / v.p_.motor.gear_ratio;  // sprocket angle
  const double u = theta * z / (2.0 * M_PI);
  const double half = M_PI / z;
  const double psi = (u - std::floor(u) - 0.5) * 2.0 * half;
  return std::cos(psi) * half / std::sin(half);
}

double Vehicle::SidePass::shoe_chordal(int w) const {
  const double p = v.p_.shoe_pitch_m;
  if (p <= 0.0 || (w != 2 && w != 5)) return 0.0;
  const double R = r[w] + v.p_.belt_base_thickness_m;
  const double travel = m.motor_angle[s] / v.p_.motor.gear_ratio * v.p_.sprocket_radius_m;
  const double u = (travel + c2[w].x) / p;
  const double half = 0.5 * p / R;
  const double psi = (u - std::floor(u) - 0.5) * 2.0 * half;
  return R * (std::cos(psi) - std::sin(half) / half);
}

// Belt length and base tension T = max(0, T_pre + k_belt (L - L_nom)).
void Vehicle::SidePass::belt_tension() {
  compute_belt(belt, c2, r);
  tr.track_length_m = belt.length;
  t_base =
      std::max(0.0, m.pretension + v.p_.belt_stiffness_n_m *
                                       (belt.length + m.span_detour_m[s] - v.geo_.track_length_m));
  m.span_detour_m[s] = 0.0;  // re-summed by span_contact for the next step
}

// Contact geometry of the belt wrapped on wheel w against a world-anchored terrain polyline:
// depth (before the shoe-pitch term) and the contact normal (ns along the heading, nz up).
// q < 0: the default terrain (Terrain::wheel_height); else the load-dependent wrap with this q.
void Vehicle::SidePass::arc_geometry(int w, double q, double& delta, double& ns, double& nz) const {
  const int nw = v.p_.wheel_samples;
  const double rw = r[w];
  const btVector3& c = wc[w];
  double best_d2 = 1e30;
  double best_s = 0.0, best_z = 0.0;
  double prev_s = 0.0, prev_h = 0.0;
  double h_centre = -1e30;
  // Samples anchored to the world along the heading (not to the wheel), so the sampled
  // terrain polyline does not change shape as the wheel moves over a sharp edge: the contact
  // depth stays continuous (wheel-anchored samples made steps/strips chatter).
  const double pitch_s = 2.0 * rw / nw;
  const double s_c = c.dot(es);
  const double s_first = std::ceil((s_c - rw) / pitch_s) * pitch_s - s_c;
  for (int k = 0; k <= nw; ++k) {
    const double sk = s_first + k * pitch_s;
    if (sk > rw) break;
    const btVector3 qp = c + es * sk;
    const double hk = q < 0.0 ? v.terrain_.wheel_height(qp.x(), qp.y())
                              : v.terrain_.wheel_height_wrapped(qp.x(), qp.y(), q);
    if (std::abs(sk) <= 0.5 * pitch_s) h_centre = std::max(h_centre, hk);
    if (k > 0) {
      // distance from (0, c.z) to the segment (prev_s, prev_h)-(sk, hk)
      const double dx = sk - prev_s, dz = hk - prev_h;
      double u = ((0.0 - prev_s) * dx + (c.z() - prev_h) * dz) / (dx * dx + dz * dz);
      u = std::clamp(u, 0.0, 1.0);
      const double px = prev_s + u * dx, pz = prev_h + u * dz;
      const double d2 = px * px + (c.z() - pz) * (c.z() - pz);
      if (d2 < best_d2) {
        best_d2 = d2;
        best_s = px;
        best_z = pz;
      }
    }
    prev_s = sk;
    prev_h = hk;
  }
  if (h_centre > c.z()) {  // centre below the surface: push straight up
    delta = rw + (h_centre - c.z());
    ns = 0.0;
    nz = 1.0;
  } else {
    const double d = std::sqrt(best_d2);
    delta = rw - d;
    if (d > 1e-12) {
      ns = (0.0 - best_s) / d;
      nz = (c.z() - best_z) / d;
    } else {
      ns = 0.0;
      nz = 1.0;
    }
  }
}

// Load-dependent belt wrap solved within the step (belt_wrap_from_load, belt_wrap_time_s 0):
// the q = sin a at which the wheel's elastic contact load N(q) balances the string,
// q = min(1, N(q) / (sides T)). N falls as q rises (a steeper wrap lowers the ramp), the right
// side rises, so the root is unique: bisection on [0, 1] (10 halvings, q to 0.001), skipped
// where no corner is within reach (the q = 0 and q = 1 geometries agree). Returns q and leaves
// the geometry of that q in delta / ns / nz.
double Vehicle::SidePass::wrap_solve(int w, double& delta, double& ns, double& nz) const {
  const MaterialProps& mp = v.terrain_.props(v.terrain_.material(wc[w].x(), wc[w].y()));
  const double rw = r[w];
  const double cap = v.p_.belt_wrap_sides * std::max(t_base, 1.0);
  auto excess = [&](double q, double& d, double& a, double& b) {
    arc_geometry(w, q, d, a, b);
    const double dd = std::clamp(d + shoe_chordal(w), 0.0, rw);
    const double n_el = arc_elastic_load(mp, rw, dd);
    return q - std::min(1.0, n_el / cap);
  };
  double d1, a1, b1;
  arc_geometry(w, 1.0, d1, a1, b1);
  double d0, a0, b0;
  if (excess(0.0, d0, a0, b0) >= 0.0 || (d0 == d1 && a0 == a1 && b0 == b1)) {
    delta = d0;  // no load at q = 0 (nothing to wrap) or no corner in reach
    ns = a0;
    nz = b0;
    return 0.0;
  }
  double lo = 0.0, hi = 1.0;
  for (int i = 0; i < 10; ++i) {
    const double mid = 0.5 * (lo + hi);
    double d, a, b;
    (excess(mid, d, a, b) < 0.0 ? lo : hi) = mid;
  }
  arc_geometry(w, hi, delta, ns, nz);
  return hi;
}

// Arc contact of the belt wrapped on wheel w (W2..W6): nearest point of a world-anchored terrain
// polyline, Bekker n = 1 pressure integrated over the chord, capped damping, friction.
void Vehicle::SidePass::arc_contact(int w) {
  const double rw = r[w];
  const btVector3& c = wc[w];
  double delta, ns, nz;
  if (!v.p_.belt_wrap_from_load)
    arc_geometry(w, -1.0, delta, ns, nz);
  else if (v.p_.belt_wrap_time_s > 0.0)
    arc_geometry(w, m.wrap_q[s][w], delta, ns, nz);
  else
    m.wrap_q[s][w] = wrap_solve(w, delta, ns, nz);
  delta += shoe_chordal(w);
  if (delta <= 0.0) return;
  delta = std::min(delta, rw);
  const btVector3 n3 = es * ns + zw * nz;
  const btVector3 t3 = es * nz - zw * ns;  // (n_z, -n_s): forward along the belt
  const btVector3 cp = c - n3 * rw;
  const int8_t mat = v.terrain_.material(cp.x(), cp.y());
  const MaterialProps& mp = v.terrain_.props(mat);
  ++mat_votes[mat];
  const int carrier = m.wheel_body[w];
  const btVector3 vel_c = m.velocity_at(s, carrier, c);
  const double delta_dot = -vel_c.dot(n3);
  // Explicit contact damping is capped at 0.4 m/dt of the carrier so it can never reverse the
  // approach velocity within one step (the cause of contact chatter at 1 ms). With the implicit
  // arm coupling the damping is integrated implicitly and the material's value applies as is (the
  // physics no longer depends on dt); locked, the carrier is the whole rigid vehicle.
  const double c_max = damping_cap(carrier);
  // dFn/d(delta) = 2 b k sqrt(2 r delta). Damping: the material's, ramped in over the first mm
  // (Adams-style), or (contact_damping_time_s > 0) the track rubber's stiffness-proportional
  // damping c = t_c dFn/d(delta) where that is larger (Table 3.11: damping = 0.01 x stiffness).
  const double k_tan = 2.0 * mp.modulus_n_m2 * std::sqrt(2.0 * rw * delta);
  const double c_contact =
      std::max(std::min(mp.damping_n_s_m, c_max) * std::min(1.0, delta / 0.001),
               std::min(v.p_.contact_damping_time_s * k_tan, c_max));
  double fn = arc_elastic_load(mp, rw, delta) + c_contact * delta_dot;
  fn = std::max(0.0, fn);
  if (fn <= 0.0) return;
  if (implicit) {
    double g[4] = {};
    jac(carrier, c, n3, g);
    add_element(k_tan, c_contact, g);
  }
  m.force_at(s, carrier, n3 * fn, c);
  if (w == 2) w3_force += n3 * fn;
  wheel_n[w] += fn;
  arc_n[w] = fn;
  wheel_delta[w] = delta;
  if (w >= 2) {
    sink_sum += delta;
    ++sink_cnt;
  }
  ++contacts;
  friction(m.velocity_at(s, carrier, cp), n3, t3, fn, mp, cp);
}

// Span contact: straight belt span k (not the top run) pressed onto terrain that rises between
// wheels. Line pressure q = min(modulus, span cap) * depth along the span normal.
void Vehicle::SidePass::span_contact(int k) {
  const int wa = belt.idx[k], wb = belt.idx[(k + 1) % belt.n];
  if (wa == 0) return;  // top run W1 -> W2 never touches ground
  const btVector3 n3_out = to_world(belt.normal[k]);
  const double down = -n3_out.z();
  if (down < 0.2) return;  // span faces upward / sideways: cannot rest on the ground
  const btVector3 p0 = wc[wa] + to_world(belt.p_from[k] - c2[wa]);
  const btVector3 p1 = wc[wb] + to_world(belt.p_to[k] - c2[wb]);
  btVector3 t3 = to_world(belt.dir[k]);
  if (t3.dot(es) < 0) t3 = -t3;  // forward along the belt
  const btVector3 n3 = -n3_out;  // force on the belt from the ground points inward
  // Quadrature nodes: both span ends plus world-anchored nodes on a fixed pitch along the
  // heading in between (trapezoid weights), so the contact force is continuous as the span
  // slides over sharp terrain edges.
  const double s0 = p0.dot(es), s1 = p1.dot(es);
  const double ds = std::abs(s1 - s0);
  if (ds < 1e-4) return;
  const double pitch_sp = 0.2 / v.p_.span_samples;
  const double s_lo = std::min(s0, s1), s_hi = std::max(s0, s1);
  double node[70];
  int nn = 0;
  node[nn++] = s_lo;
  for (double sg = std::floor(s_lo / pitch_sp + 1.0) * pitch_sp; sg < s_hi && nn < 68;
       sg += pitch_sp)
    node[nn++] = sg;
  node[nn++] = s_hi;
  const double along = belt.span_len[k] / ds;  // span length per metre of heading
  if (v.p_.span_taut_string) {
    span_taut(k, wa, wb, p0, p1, t3, n3, down, s0, s1, node, nn, along);
    return;
  }
  for (int i = 0; i < nn; ++i) {
    const double w_lo = i > 0 ? node[i] - node[i - 1] : 0.0;
    const double w_hi = i + 1 < nn ? node[i + 1] - node[i] : 0.0;
    const double seg = 0.5 * (w_lo + w_hi) * along;
    if (seg <= 0.0) continue;
    const double t = (node[i] - s0) / (s1 - s0);
    const btVector3 q = p0 + (p1 - p0) * t;
    const double hq = v.terrain_.height(q.x(), q.y());
    const double depth = (hq - q.z()) * down;
    if (depth <= 0.0) continue;
    const int8_t mat = v.terrain_.material(q.x(), q.y());
    const MaterialProps& mp = v.terrain_.props(mat);
    const double modulus = std::min(mp.modulus_n_m2, v.p_.span_modulus_max_n_m2);
    const btVector3 vq = span_velocity(wa, wb, q, t);
    const double depth_dot = -vq.dot(n3);
    const double c_span = span_damping(mp, wa, wb, belt.span_len[k]);
    double fn = modulus * depth * seg + c_span * seg * std::min(1.0, depth / 0.001) * depth_dot;
    fn = std::max(0.0, fn);
    if (fn <= 0.0) continue;
    if (implicit) {
      double g[4] = {};
      jac(m.wheel_body[wa], wc[wa], n3 * (1.0 - t), g);
      jac(m.wheel_body[wb], wc[wb], n3 * t, g);
      add_element(modulus * seg, c_span * seg * std::min(1.0, depth / 0.001), g);
    }
    span_load(wa, wb, t, q, vq, n3, t3, fn, mat, mp);
  }
}

btVector3 Vehicle::SidePass::span_velocity(int wa, int wb, const btVector3& q, double t) const {
  const btVector3 va = m.velocity_at(s, m.wheel_body[wa], q);
  const btVector3 vbv = m.velocity_at(s, m.wheel_body[wb], q);
  return va * (1.0 - t) + vbv * t;
}

double Vehicle::SidePass::span_damping(const MaterialProps& mp, int wa, int wb,
                                       double span_len) const {
  return std::min(mp.damping_n_s_m / 0.3,
                  std::min(damping_cap(m.wheel_body[wa]), damping_cap(m.wheel_body[wb])) /
                      std::max(span_len, 0.05));
}

void Vehicle::SidePass::span_load(int wa, int wb, double t, const btVector3& q, const btVector3& vq,
                                  const btVector3& n3, const btVector3& t3, double fn, int8_t mat,
                                  const MaterialProps& mp) {
  m.force_at(s, m.wheel_body[wa], n3 * (fn * (1.0 - t)), wc[wa]);
  m.force_at(s, m.wheel_body[wb], n3 * (fn * t), wc[wb]);
  if (wa == 2) w3_force += n3 * (fn * (1.0 - t));
  if (wb == 2) w3_force += n3 * (fn * t);
  wheel_n[wa] += fn * (1.0 - t);
  wheel_n[wb] += fn * t;
  ++mat_votes[mat];
  ++contacts;
  friction(vq, n3, t3, fn, mp, q);
}

// Taut-string span (span_taut_string). The belt between two wheels is a tensioned steel-cord
// band with almost no bending stiffness (Table 3.11: 144 N mm/deg per shoe joint about the lateral
// axis, i.e. a bending length sqrt(EI / T) of ~25 mm at T ~ 350 N), so terrain rising above the
// span's chord (an edge of a ditch or step, a bump, an obstacle under the front incline) pushes
// it off the chord and the belt runs over the upper convex hull of that terrain: straight between
// the hull vertices, kinked at each. The ground carries a kink with the force T (sin a_in -
// sin a_out) along the span normal (string statics; its sum is the pull T on the two wheels
// towards the terrain), and the detour lengthens the belt, which raises T by k_belt x detour
// (used by the next step's belt_tension: the steel cord is what makes the track stiff against a
// sharp edge, where the line-pressure model with its cap gave way by centimetres). In series with
// the rubber-on-ground compliance: a vertex never carries more than the material's contact
// pressure over its node. Damping and friction as in the line-pressure model.
void Vehicle::SidePass::span_taut(int k, int wa, int wb, const btVector3& p0, const btVector3& p1,
                                  const btVector3& t3, const btVector3& n3, double down, double s0,
                                  double s1, const double* node, int nn, double along) {
  // Terrain depth above the chord at the nodes; hull over (u along the span, depth).
  const double len = belt.span_len[k];
  double u[72], d[72], tq[72];
  int np = 0;
  u[np] = 0.0;
  d[np] = 0.0;
  tq[np++] = 0.0;
  for (int i = 0; i < nn; ++i) {
    const double t = (node[i] - s0) / (s1 - s0);
    if (t <= 1e-6 || t >= 1.0 - 1e-6) continue;
    const btVector3 q = p0 + (p1 - p0) * t;
    // Above the chord through the belt surface at the two wheels: the belt under a loaded wheel
    // is pressed into the ground by that wheel's contact depth (already carried by its arc).
    const double depth = (v.terrain_.height(q.x(), q.y()) - q.z()) * down -
                         ((1.0 - t) * wheel_delta[wa] + t * wheel_delta[wb]);
    if (depth <= 0.0) continue;
    u[np] = t * len;
    d[np] = depth;
    tq[np++] = t;
  }
  if (np == 1) return;  // nothing above the chord
  u[np] = len;
  d[np] = 0.0;
  tq[np++] = 1.0;
  // Nodes in increasing u (the heading may run against the span direction).
  for (int i = 1; i < np; ++i)
    for (int j = i; j > 0 && u[j] < u[j - 1]; --j) {
      std::swap(u[j], u[j - 1]);
      std::swap(d[j], d[j - 1]);
      std::swap(tq[j], tq[j - 1]);
    }
  // Upper convex hull (monotone chain).
  int h[72];
  int nh = 0;
  for (int i = 0; i < np; ++i) {
    while (nh >= 2 && (u[h[nh - 1]] - u[h[nh - 2]]) * (d[i] - d[h[nh - 2]]) -
                              (d[h[nh - 1]] - d[h[nh - 2]]) * (u[i] - u[h[nh - 2]]) >=
                          0.0)
      --nh;
    h[nh++] = i;
  }
  double path = 0.0;
  for (int j = 1; j < nh; ++j) path += std::hypot(u[h[j]] - u[h[j - 1]], d[h[j]] - d[h[j - 1]]);
  m.span_detour_m[s] += std::max(0.0, path - len);
  const double pitch_sp = 0.2 / v.p_.span_samples;
  for (int j = 1; j + 1 < nh; ++j) {
    const int a = h[j - 1], i = h[j], b = h[j + 1];
    const double lin = std::hypot(u[i] - u[a], d[i] - d[a]);
    const double lout = std::hypot(u[b] - u[i], d[b] - d[i]);
    double fn = t_base * ((d[i] - d[a]) / lin - (d[b] - d[i]) / lout);
    if (!(fn > 0.0)) continue;
    const double t = tq[i];
    const btVector3 q = p0 + (p1 - p0) * t;
    const int8_t mat = v.terrain_.material(q.x(), q.y());
    const MaterialProps& mp = v.terrain_.props(mat);
    const double seg = pitch_sp * along;
    fn = std::min(fn, mp.modulus_n_m2 * d[i] * seg);
    const btVector3 vq = span_velocity(wa, wb, q, t);
    const double depth_dot = -vq.dot(n3);
    const double c_span = span_damping(mp, wa, wb, len);
    fn = std::max(0.0, fn + c_span * seg * std::min(1.0, d[i] / 0.001) * depth_dot);
    if (fn <= 0.0) continue;
    span_load(wa, wb, t, q, vq, n3, t3, fn, mat, mp);
  }
}

// Lateral stiction (bristle model). The regularised friction has no force at zero slip, so a
// parked rover would creep on side slopes. Two ground-anchored lateral bristles per track (front
// half at W3, rear half at W6) hold it: force -k d - c v, capped at mu_s N minus the lateral
// friction already acting, so the total never exceeds Coulomb; the bristle slides (d clamped)
// beyond that.
void Vehicle::SidePass::lateral_bristles() {
  const btVector3 lat_h = zw.cross(es);
  const int pts[2] = {2, 5};
  const double n_half[2] = {wheel_n[1] + wheel_n[2] + wheel_n[3], wheel_n[4] + wheel_n[5]};
  const double kb = v.p_.bristle_stiffness_n_m;
  for (int k = 0; k < 2; ++k) {
    double& d = m.bristle[s][k];
    const btVector3 gp = wc[pts[k]] - zw * r[pts[k]];
    const double v_lat = m.velocity_at(s, kNoBody, gp).dot(lat_h);
    const MaterialProps& mp = v.terrain_.props(tr.material);
    const double coulomb = mp.mu_static * n_half[k];
    const double lateral_room =  // friction circle: what the along-track sliding leaves sideways
        v.p_.bristle_friction_circle
            ? std::sqrt(std::max(0.0, coulomb * coulomb - long_force[k] * long_force[k]))
            : coulomb;
    const double cap = std::max(0.0, lateral_room - std::abs(lat_force[k]));
    if (n_half[k] <= 0.0 || kb <= 0.0) {
      d = 0.0;
      continue;
    }
    d += v_lat * dt;
    const double d_max = cap / kb;
    d = std::clamp(d, -d_max, d_max);
    double f = -kb * d - v.p_.bristle_damping_n_s_m * v_lat;
    f = std::clamp(f, -cap, cap);
    m.force_at(s, kNoBody, lat_h * f, gp);
  }
}

// Belt tension on the wrapped wheels. Tight-side excess: ground traction sum_ft enters the belt
// on the lower run and reaches the sprocket through the rear incline (forward drive) or through
// the front spans (reverse).
void Vehicle::SidePass::belt_forces() {
  const double dT = std::abs(sum_ft);
  double g_belt[4] = {};
  tr.tension_n[0] = t_base + dT;
  tr.tension_n[1] = t_base;
  for (int k = 0; k < belt.n; ++k) {
    // span k from idx[k] to idx[k+1] with tension t_base; pulls both ends toward each other.
    const int wa = belt.idx[k], wb = belt.idx[(k + 1) % belt.n];
    const btVector3 u = to_world(belt.dir[k]);
    double tk = t_base;
    const bool rear_incline = (wb == 0);
    const bool front_top = (wa == 0);
    if (sum_ft > 0 && rear_incline) tk += dT;
    if (sum_ft < 0 && front_top) tk += dT;
    m.force_at(s, m.wheel_body[wa], u * tk, wc[wa]);
    m.force_at(s, m.wheel_body[wb], -u * tk, wc[wb]);
    if (wa == 2) w3_force += u * tk;
    if (wb == 2) w3_force -= u * tk;
    if (implicit) {  // dL/dtheta: moving a wheel along its belt force shortens the belt
      jac(m.wheel_body[wa], wc[wa], u, g_belt);
      jac(m.wheel_body[wb], wc[wb], -u, g_belt);
    }
  }
  if (t_base > 0.0) add_element(v.p_.belt_stiffness_n_m, 0.0, g_belt);
  // The lower-run part of the tight side: on the wheel next to the sprocket the excess also pulls
  // along the adjacent span (W6 forward in forward drive, W2 down to W3 in reverse); the hull
  // takes the opposite force (the ground friction on the hull closes the balance).
  if (dT > 0.0 && belt.n >= 3) {
    const int k_adj = sum_ft > 0 ? belt.n - 2 : 1;  // span W5->W6 (into the last wheel) / W2->W3
    const int w_end = sum_ft > 0 ? belt.idx[belt.n - 1] : belt.idx[1];
    btVector3 u = to_world(belt.dir[k_adj]);  // direction of that span in traversal order
    const btVector3 pull = sum_ft > 0 ? -u * dT : u * dT;  // toward the lower run
    m.force_at(s, m.wheel_body[w_end], pull, wc[w_end]);
    m.force_at(s, kNoBody, -pull, wc[w_end]);
  }
}

// Springs S1..S3 (Eq. 3.38 + damper).
void Vehicle::SidePass::springs() {
  for (int k = 0; k < 3; ++k) {
    const int b0 = m.spring_body[k][0], b1 = m.spring_body[k][1];
    const btVector3 p0 = m.world_point(s, b0, m.spring_local[s][k][0]);
    const btVector3 p1 = m.world_point(s, b1, m.spring_local[s][k][1]);
    btVector3 d = p1 - p0;
    const double len = d.length();
    if (len < 1e-9) continue;
    d /= len;
    const double ldot = (m.velocity_at(s, b1, p1) - m.velocity_at(s, b0, p0)).dot(d);
    const SpringGeometry& sg = v.geo_.spring[k];
    double f = m.spring_preload[k];  // at (or beyond) L_max the stop carries the rest
    if (len < sg.l_max_m)
      f += sg.stiffness_n_m * (sg.l_max_m - len) - v.p_.spring_damping_n_s_m * ldot;
    f = std::max(0.0, f);
    if (implicit && len < sg.l_max_m && f > 0.0) {
      double g[4] = {};
      jac(b1, p1, d, g);
      jac(b0, p0, -d, g);
      add_element(sg.stiffness_n_m, v.p_.spring_damping_n_s_m, g);
    }
    m.force_at(s, b1, d * f, p1);
    m.force_at(s, b0, -d * f, p0);
    tr.spring_force_n[k] = f;
    tr.spring_length_m[k] = len;
  }
}

// Implicit (backward-Euler) coupling of the light arms. The arms (1.2-2.5 kg, ~5e-3 kg m^2 about
// their pivots) sit between the stiff ground contact, the belt (k_belt through the wrap geometry,
// up to ~1e6 N/m at a wheel) and the spring-dampers; integrated explicitly at 1 ms those elements
// give the arms a mode at omega*dt ~ 1..2, the edge of stability of Bullet's semi-implicit Euler:
// a numerical arm chatter that is not in the thesis's multibody (its integrator is implicit).
// Here the force elements above also stamped their linearised stiffness K and damping C into a
// 4x4 system in the arms' absolute angles theta (about the hull pivots D, F, F, E, hull taken as
// the reference), and the generalised torque on each arm is replaced by the backward-Euler one:
//   (I + dt C + dt^2 K) dw = dt (tau - dt K w),   tau_applied = I dw / dt,
// applied as the correction couple (tau_applied - tau) between the arm and the hull (internal:
// momentum is conserved; with the suspension locked the couple acts inside one rigid body and
// is skipped). Explicit force evaluation stays, so the cost is one 4x4 solve per side.
void Vehicle::SidePass::implicit_arms() {
  if (!implicit) return;
  const btVector3 g = bt(0, 0, -v.p_.gravity_m_s2);
  const btVector3 w_hull = m.hull->getAngularVelocity();
  double A[4][5];
  for (int a = 0; a < 4; ++a) {
    btRigidBody* b = m.arm[s][a];
    const btVector3 r = b->getCenterOfMassPosition() - pivot[a];
    const btVector3 f = b->getTotalForce() + g * v.p_.arm_mass_kg[a];
    const double tau = yh.dot(b->getTotalTorque() + r.cross(f));
    double kw = 0.0;
    for (int j = 0; j < 4; ++j) {
      const double wj = yh.dot(m.arm[s][j]->getAngularVelocity() - w_hull);
      kw += K[a][j] * wj;
      A[a][j] = dt * C[a][j] + dt * dt * K[a][j];
    }
    A[a][a] += m.arm_inertia_pivot[a];
    A[a][4] = dt * (tau - dt * kw);
    tau_arm[a] = tau;
  }
  // Gaussian elimination with partial pivoting (A is symmetric positive definite).
  for (int c = 0; c < 4; ++c) {
    int piv = c;
    for (int i = c + 1; i < 4; ++i)
      if (std::abs(A[i][c]) > std::abs(A[piv][c])) piv = i;
    if (piv != c)
      for (int j = 0; j < 5; ++j) std::swap(A[c][j], A[piv][j]);
    for (int i = c + 1; i < 4; ++i) {
      const double f = A[i][c] / A[c][c];
      for (int j = c; j < 5; ++j) A[i][j] -= f * A[c][j];
    }
  }
  double dw[4];
  for (int i = 3; i >= 0; --i) {
    double acc = A[i][4];
    for (int j = i + 1; j < 4; ++j) acc -= A[i][j] * dw[j];
    dw[i] = acc / A[i][i];
  }
  for (int a = 0; a < 4; ++a) {
    const double tau_c = m.arm_inertia_pivot[a] * dw[a] / dt - tau_arm[a];
    if (!std::isfinite(tau_c)) continue;
    m.arm[s][a]->applyTorque(yh * tau_c);
    m.hull->applyTorque(-yh * tau_c);
  }
}

// Motor, gearbox and belt degree of freedom (semi-implicit).
void Vehicle::SidePass::drive(const double duty[2], double vbus) {
  const MotorParams& mo = v.p_.motor;
  const double omega_m = mo.gear_ratio * m.omega[s];
  const double u_mot = std::clamp(duty[s], -1.0, 1.0) * vbus;
  const double i_a = (u_mot - mo.ke_v_s_rad * omega_m) / mo.resistance_ohm;
  const double tau_motor = mo.kt_nm_a * i_a - mo.coulomb_friction_nm * std::tanh(omega_m / 2.0) -
                           mo.viscous_friction_nm_s * omega_m;
  const double tau_out = mo.gear_ratio * mo.efficiency * tau_motor;
  const double rs = v.p_.sprocket_radius_m;
  const double tau_rr = rs * sum_rr * std::tanh(vb / 0.01);
  const double tau_net = tau_out - rs * sum_ft - tau_rr;
  const double slope =
      mo.gear_ratio * mo.gear_ratio * mo.efficiency *
          (mo.kt_nm_a * mo.ke_v_s_rad / mo.resistance_ohm + mo.viscous_friction_nm_s) +
      rs * rs * sum_slope + rs * sum_rr * rs / 0.01;
  if (v.imposed_drive_)
    m.omega[s] = v.imposed_omega_[s];  // a motion constraint: the load does not slow it
  else
    m.omega[s] += dt * tau_net / (m.belt_inertia + dt * slope);
  m.motor_angle[s] += dt * mo.gear_ratio * m.omega[s];
  v.battery_current_a_ += duty[s] * i_a;
  tr.current_a = i_a;
  tr.drive_torque_nm = tau_out;
}

// Ground-truth record of the side (loads, slip, material, suspension angles).
void Vehicle::SidePass::truth() {
  tr.sprocket_speed_rad_s = m.omega[s];
  tr.motor_angle_rad = m.motor_angle[s];
  tr.traction_n = sum_ft;
  for (int w = 2; w < 6; ++w) tr.normal_load_n[w - 2] = wheel_n[w];
  tr.sinkage_m = sink_cnt > 0 ? sink_sum / sink_cnt : 0.0;
  const double v_fwd = m.hull->getLinearVelocity().dot(es);
  tr.slip = std::abs(vb) > 1e-3 ? 1.0 - v_fwd / vb : 0.0;
  tr.contacts = contacts;
  int best = 0;
  for (int i = 1; i < kMaterialCount; ++i)
    if (mat_votes[i] > mat_votes[best]) best = i;
  tr.material = static_cast<int8_t>(best);
  tr.w3_axle_force_hull[0] = w3_force.dot(ex);
  tr.w3_axle_force_hull[1] = w3_force.dot(ez);
  // Suspension angles in the thesis convention (Fig. 3.13, X rearward, absolute in the side plane).
  auto sp = [&](const btVector3& p) {
    const btVector3 d = p - a_world;
    return V2{-d.dot(es), d.z()};  // thesis X (rearward), Z (up)
  };
  const VehicleGeometry& g = v.geo_;
  auto hinge_w = [&](Point2 h, int body) {
    const btVector3 com = body == kNoBody ? m.hull_com_v : m.arm_com_v[s][body];
    const double hy = s == 0 ? 0.5 * g.track_gauge_m : -0.5 * g.track_gauge_m;
    return m.world_point(s, body, bt(h.x, hy, h.z) - com);
  };
  const V2 F = sp(hinge_w(g.hinge_f, kNoBody)), E = sp(hinge_w(g.hinge_e, kNoBody));
  const V2 D = sp(hinge_w(g.hinge_d, kNoBody));
  const V2 I = sp(wc[4]), K = sp(wc[3]), M = sp(wc[5]);
  const V2 N = sp(m.world_point(s, kFsa, m.spring_local[s][2][1]));
  tr.joint_rad[0] = std::atan2(I.x - F.x, -(I.z - F.z));
  tr.joint_rad[1] = std::atan2(-(K.x - F.x), K.z - F.z) - g.alpha1_rad;
  tr.joint_rad[2] = std::atan2(M.x - E.x, -(M.z - E.z));
  tr.joint_rad[3] = std::atan2(-(N.x - D.x), N.z - D.z);
}

// Load-dependent belt wrap (belt_wrap_from_load). A string of tension T (the slack-side belt
// tension t_base, the one the ground run carries) loaded by a point force N leaves the load point
// at the angle a with sides x T sin a = N, so the belt under a wheel can follow a terrain corner
// down only as steeply as tan a: a wheel pressing hard follows the belt into a pit, one that has
// lost its load (a locked rover tipping over an edge) is held level by a straight belt (the
// hope of issue 15 was that the rover then pivots on the corner and drops; measured, the held-up
// wheels carry it instead and the locked ditch gets smoother, sim/README.md). The steel-cord belt
// has almost no bending stiffness (Table 3.11, section 3.2.1), so the string balance is the whole
// of it. The wheel's own arc load of this step
// sets the next step's q through a first-order lag of belt_wrap_time_s: the loop (q -> ramp height
// -> contact depth -> N -> q) has a gain of k_contact x distance / T (~30 at 0.2 m past a corner
// on paved), so a one-step update would flip between the two extremes every step.
void Vehicle::SidePass::wrap_update() {
  if (!v.p_.belt_wrap_from_load || v.p_.belt_wrap_time_s <= 0.0) return;  // 0: wrap_solve
  const double tension = t_base;
  const double a = std::min(1.0, dt / v.p_.belt_wrap_time_s);
  for (int w = 1; w < 6; ++w) {
    const double target =
        tension > 1.0 ? std::min(1.0, arc_n[w] / (v.p_.belt_wrap_sides * tension)) : 1.0;
    m.wrap_q[s][w] += a * (target - m.wrap_q[s][w]);
  }
}

void Vehicle::side_forces(int s, double dt, const double duty[2], double vbus) {
  SidePass pass(*this, s, dt);
  pass.belt_tension();
  for (int w = 1; w < 6; ++w) pass.arc_contact(w);
  for (int k = 0; k < pass.belt.n; ++k) pass.span_contact(k);
  pass.lateral_bristles();
  pass.belt_forces();
  pass.springs();
  pass.implicit_arms();
  pass.drive(duty, vbus);
  pass.truth();
  pass.wrap_update();
}

void Vehicle::hull_position(double out[3]) const {
  const btVector3 a = impl_->hull->getCenterOfMassTransform() * (-impl_->hull_com_v);
  out[0] = a.x();
  out[1] = a.y();
  out[2] = a.z();
}
void Vehicle::cog_position(double out[3]) const {
  const btVector3 c = impl_->hull->getCenterOfMassPosition();
  out[0] = c.x();
  out[1] = c.y();
  out[2] = c.z();
}
void Vehicle::hull_quaternion(double wxyz[4]) const {
  const btQuaternion q = impl_->hull->getOrientation();
  wxyz[0] = q.w();
  wxyz[1] = q.x();
  wxyz[2] = q.y();
  wxyz[3] = q.z();
}
void Vehicle::hull_velocity(double out[3]) const {
  const btVector3 v = impl_->hull->getLinearVelocity();
  out[0] = v.x();
  out[1] = v.y();
  out[2] = v.z();
}
void Vehicle::point_velocity(const double p_body[3], double out[3]) const {
  const btTransform& t = impl_->hull->getCenterOfMassTransform();
  const btVector3 wp = t * (bt(p_body[0], p_body[1], p_body[2]) - impl_->hull_com_v);
  const btVector3 v = impl_->hull->getVelocityInLocalPoint(wp - t.getOrigin());
  out[0] = v.x();
  out[1] = v.y();
  out[2] = v.z();
}
void Vehicle::hull_angular_velocity_body(double out[3]) const {
  const btVector3 w = impl_->hull->getAngularVelocity();
  const btMatrix3x3& R = impl_->hull->getCenterOfMassTransform().getBasis();
  const btVector3 wb = R.transpose() * w;
  out[0] = wb.x();
  out[1] = wb.y();
  out[2] = wb.z();
}
void Vehicle::hull_rpy(double out[3]) const {
  btScalar yaw, pitch, roll;
  impl_->hull->getCenterOfMassTransform().getBasis().getEulerZYX(yaw, pitch, roll);
  out[0] = roll;
  out[1] = pitch;
  out[2] = yaw;
}

}  // namespace polibot::sim
