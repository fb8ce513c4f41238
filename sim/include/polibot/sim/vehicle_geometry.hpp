#pragma once
// Polibot side geometry as the simulator needs it: every point of the linkage in the HULL frame
// (origin A = sprocket W1 centre, x forward, z up, metres), at the calibration configuration of
// the shared geometry file (onboard/suspension/params/polibot_geometry.yaml, thesis Fig. 3.13 /
// Appendix B). One source of truth: the sim never restates a dimension of the linkage.
//
// load_vehicle_geometry(path) is the ONLY function that reads the geometry file: it calls the
// suspension library's loader (polibot::suspension::load_geometry) and side_frame_points() at the
// file's calibration configuration and re-expresses the points in the hull frame.
// Errors: throws polibot::core::ParamError naming the key (missing/unknown/out of
// range/inconsistent).
#include <string>

namespace polibot::sim {

struct Point2 {
  double x = 0.0;  // m, hull frame, forward
  double z = 0.0;  // m, hull frame, up
};

struct SpringGeometry {
  double l_max_m = 0.15;           // L_max,i (Eq. 3.38)
  double preload_n = 0.0;          // F_pre,i (file value; the vehicle params may override)
  double stiffness_n_m = 12000.0;  // k
};

struct VehicleGeometry {
  // Wheel centres W1..W6 (index 0..5) and radii r1..r6.
  Point2 wheel[6];
  double radius_m[6] = {};
  // Hinges: D (FSA on SF), F (bogie on SF; BRA on BFA), E (RSA on SF).
  Point2 hinge_d, hinge_f, hinge_e;
  // Spring attachments: S3 B (SF) - N (FSA); S1 J (BFA) - H (BRA); S2 C (SF) - L (RSA).
  Point2 b, n, j, h, c, l;
  SpringGeometry spring[3];              // S1, S2, S3
  double alpha1_rad = 0.0;               // bogie arm angle (theta2 + alpha1 is the F->K direction)
  double calibration_joint_rad[4] = {};  // theta1..theta4 of the calibration pose
  double calibration_x_a_m = 0.0;        // X_A (rearward distance of A from the W3 contact point)
  double calibration_pitch_rad = 0.0;    // theta of the calibration pose, thesis sign (nose down +)
  double calibration_z_a_m = 0.0;        // Z_A, height of A over the ground at calibration
  Point2 cog;                            // vehicle CoG in the hull frame (Table 4.6)
  double mass_kg = 0.0;                  // analytical-model mass of the file (info only)
  double track_length_m = 0.0;           // L_nom
  double track_width_m = 0.0;            // b
  double track_gauge_m = 0.0;            // distance between track centre lines
  double pretension_n = 0.0;             // track tension at L_nom (file calibration)
};

VehicleGeometry load_vehicle_geometry(const std::string& path);

}  // namespace polibot::sim
