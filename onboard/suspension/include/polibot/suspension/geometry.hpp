#pragma once
// Polibot suspension geometry (one side): the parameters of thesis Fig. 3.13 / Appendix A, the
// loop-closure kinematics of Appendix B (B.1-B.17) and the track path (B.18-B.24, B.27-B.28).
// The single source of truth for the analytical model (polibot_suspension_model) and for the
// simulator, which places its bodies with side_frame_points().
//
// FRAMES
//  Thesis frame (used by the model and by the numbers in polibot_geometry.yaml):
//    origin on the ground under the front road wheel W3 (X_CP3 = 0 in the static tests),
//    X along the ground REARWARD (from W3 towards W6), Z up. The subframe SF has its origin at
//    A (sprocket W1 centre) and is rotated by the pitch theta (counter-clockwise in the X-Z plane
//    drawn with X to the right, i.e. theta > 0 raises the rear: nose down). theta1..theta4 are
//    absolute link angles (Table 3.9), as in Eqs. B.1-B.8.
//  Side frame (what side_frame_points() returns, for the simulator):
//    same origin and same z (up), x FORWARD: x_side = -X_thesis, z_side = Z_thesis. Seen from
//    the left side of the rover the front is to the LEFT of the thesis drawing and to +x here.
//    In the side frame the thesis pitch theta is the ISO 8855 / REP-103 pitch (x forward, y left,
//    z up): theta > 0 is nose down. Both tracks use the same 2-D side-frame coordinates.
// UNITS: metres, radians, newtons, kilograms everywhere in this API (the YAML file is in mm/deg).
#include <array>
#include <string>

#include "polibot/core/params.hpp"

namespace polibot::suspension {

struct Vec2 {
  double x = 0.0;  // thesis frame: X (rearward); side frame: x (forward), m
  double z = 0.0;  // up, m
};

// Points of the kinematic scheme (Fig. 3.13, Table 3.8).
enum PointId : int {
  kPointA = 0,  // SF reference point = sprocket W1 centre
  kPointB,      // S3 upper mount on SF
  kPointC,      // S2 upper mount on SF
  kPointD,      // FSA hinge on SF
  kPointE,      // RSA hinge on SF
  kPointF,      // bogie hinge on SF (BFA and BRA)
  kPointG,      // centre of gravity (on SF)
  kPointH,      // S1 end on BRA
  kPointI,      // W5 centre (BRA)
  kPointJ,      // S1 end on BFA
  kPointK,      // W4 centre (BFA)
  kPointL,      // S2 lower end on RSA
  kPointM,      // W6 centre (RSA)
  kPointN,      // S3 lower end on FSA
  kPointO,      // W2 (idler) centre on FSA
  kPointS,      // FSA elbow (end of the adjustable length d11)
  kPointP,      // W3 centre on FSA
  kNumPoints
};

struct SpringParams {
  double l_max_m = 0.0;            // L_max,i (Eq. 3.38), m
  double preload_n = 0.0;          // F_pre,i, N
  double stiffness_n_per_m = 0.0;  // k, N/m
};

// Suspension configuration: the seven degrees of freedom of Table 3.9 (thesis frame).
struct SuspensionConfig {
  double x_a_m = 0.0;                 // X_A, m
  double z_a_m = 0.0;                 // Z_A, m
  double theta_rad = 0.0;             // theta, SF pitch, rad
  std::array<double, 4> joint_rad{};  // theta1 (BRA), theta2 (BFA), theta3 (RSA), theta4 (FSA)
};

struct PolibotGeometry {
  std::array<double, 16> d_m{};             // d[1]..d[15] of Fig. A.1, m (d[0] unused)
  std::array<double, 5> alpha_rad{};        // alpha[1]..alpha[4], rad (alpha[0] unused)
  std::array<double, 7> wheel_radius_m{};   // r[1]..r[6]: W1 sprocket, W2 idler, W3..W6, m
  std::array<SpringParams, 3> spring{};     // S1 (bogie), S2 (rear), S3 (front)
  double mass_kg = 0.0;                     // whole robot; each side carries half (Eq. C.2)
  double cog_x_m = 0.0;                     // X_G^v, SF frame from A, m
  double cog_z_m = 0.0;                     // Z_G^v, m
  double track_length_m = 0.0;              // L_nom, m
  double first_to_last_road_wheel_m = 0.0;  // W3-W6 centre distance on flat ground, m
  double track_width_m = 0.0;               // b, contact patch width, m
  double track_gauge_m = 0.0;               // B, distance between the tracks, m
  double gravity_m_s2 = 9.81;
  SuspensionConfig calibration_config;    // measured baseline used to reconstruct the geometry
  double calibration_pretension_n = 0.0;  // track tension assumed at the calibration point, N
  double calibration_tolerance_m = 0.0;   // closure tolerance of the consistency check, m

  double side_weight_n() const { return 0.5 * mass_kg * gravity_m_s2; }  // W of Eq. C.2
};

// Reads and validates the geometry file. Throws polibot::core::ParamError naming the key for a
// missing/unknown/out-of-range value, and for values that are inconsistent with each other
// (the loop closures at the calibration configuration miss the stated dimensions).
PolibotGeometry load_geometry(const std::string& path);
// Same, from an already opened reader (tests, embedded files). Calls reader.finish().
PolibotGeometry parse_geometry(core::ParamReader& reader);
// The consistency check alone (throws ParamError naming the most responsible key).
void check_geometry_consistency(const PolibotGeometry& g, const std::string& source);
// The geometry file named by the default world description (world.yaml in the config folder,
// see polibot/core/resources.hpp). Throws if there is none.
std::string default_geometry_path();

// All points of Fig. 3.13 in the THESIS frame, Eqs. B.1-B.15 generalised to every hinge and
// spring end. Pure function, no allocation.
struct ThesisPoints {
  std::array<Vec2, kNumPoints> p{};
  const Vec2& operator[](int id) const { return p[static_cast<std::size_t>(id)]; }
};
ThesisPoints thesis_frame_points(const PolibotGeometry& g, const SuspensionConfig& q);

// The track path: six straight segments between wheel tangency points and the arcs between
// them (B.18-B.24). Segment k runs from wheel k+1 to wheel k+2 (k = 0: W1->W2, ..., 5: W6->W1),
// i.e. counter-clockwise in the thesis drawing. Road wheels W4/W5 that sit above the straight
// line joining their neighbours' tangents (concave terrain under the track) become a kink at the
// point where the track is pressed against them; a sprocket/idler on the outside of the loop
// uses the crossed tangents of B.27-B.28. Arcs use the 2*pi wrap of the B.24 footnote.
enum class WheelWrap : int { kInside = 1, kKink = 0, kOutside = -1 };
struct TrackGeometry {
  bool valid = false;               // false: wheels overlap / no tangent exists
  double length_m = 0.0;            // L_track (B.24)
  std::array<Vec2, 6> seg_start{};  // tangency point on the segment's first wheel
  std::array<Vec2, 6> seg_end{};    // tangency point on its second wheel
  std::array<double, 6> seg_length_m{};
  std::array<double, 6> arc_m{};  // arc on wheel i+1 (index 0 = W1)
  std::array<WheelWrap, 6> wrap{};
};
TrackGeometry compute_track(const PolibotGeometry& g, const ThesisPoints& pts);
// The same for any six-wheel loop ordered like Polibot's: 0 top (sprocket), 1 front idler,
// 2 first road wheel, 3-4 middle road wheels (may become kinks), 5 last road wheel; centres in
// the thesis frame, radii > 0 (also used for the X-shaped suspension of Appendix D).
TrackGeometry compute_track_loop(const std::array<Vec2, 6>& centres,
                                 const std::array<double, 6>& radii);

// For the simulator: every hinge, wheel centre and spring end in the SIDE frame (x forward,
// z up, origin under W3 as above).
struct SideFramePoints {
  Vec2 sprocket_a;                   // A = W1 centre (SF reference)
  Vec2 hinge_d, hinge_e, hinge_f;    // FSA, RSA, bogie hinges on SF
  Vec2 fsa_elbow_s;                  // S
  Vec2 cog;                          // G
  std::array<Vec2, 6> wheel_center;  // W1..W6
  std::array<double, 6> wheel_radius_m;
  std::array<std::array<Vec2, 2>, 3> spring_end;  // S1: {J, H}, S2: {C, L}, S3: {B, N}
  double pitch_rad = 0.0;  // theta (ISO pitch in the side frame, nose down > 0)
};
SideFramePoints side_frame_points(const PolibotGeometry& g, const SuspensionConfig& q);

// Spring lengths L1..L3 (B.9-B.11 with the true distance between the spring ends), m.
std::array<double, 3> spring_lengths(const ThesisPoints& pts);

}  // namespace polibot::suspension
