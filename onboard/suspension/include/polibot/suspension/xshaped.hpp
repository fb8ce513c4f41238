#pragma once
// Quasi-static model of the X-shaped passively suspended tracked robot of Sun et al. used for
// comparison in thesis section 4.2.3 / Appendix D, with the kinematically equivalent scheme of
// Fig. 4.16(b): four road wheels on prismatic elastic elements normal to the central frame, a
// front idler and a rear sprocket fixed on the frame, a constant-length track.
// 12 unknowns: X_G, Z_G, theta, L_1..L_4, F_z1..F_z4, T. 12 equations:
//   D.1 X_B = X_CP3;  D.2-D.5 contact (complementarity, as the Polibot model);  D.6 L_track =
//   L_nom; D.7-D.10 balance of each wheel along its elastic element (ground load, spring, and the
//   track tension of the two segments meeting the wheel: D.7/D.10 generalised to every wheel); D.11
//   sum F_z = W;  D.12 moments about B.
// Frame: thesis frame (X rearward, Z up, origin under the first road wheel). Units m, N, rad.
#include <Eigen/Core>
#include <array>

#include "polibot/suspension/geometry.hpp"
#include "polibot/suspension/model.hpp"

namespace polibot::suspension {

struct XShapedParams {
  double wheel_radius_m = 0.065;    // all wheels = Polibot W3 (section 4.2.3)
  double first_to_last_m = 0.630;   // W3-W6 of Polibot (section 4.2.3)
  double idler_offset_m = 0.150;    // DESIGN: idler/sprocket centres beyond the end road wheels
  double idler_height_m = 0.100;    // DESIGN: ... and above the road wheel centres at L_nominal
  double nominal_length_m = 0.110;  // DESIGN: elastic element length at the static equilibrium
  SpringParams spring{0.150, 0.0,
                      3000.0};  // DESIGN: Polibot's spring (12 N/mm) through the scissor
                                // linkage, motion ratio 0.5 -> 12 * 0.5^2 = 3 N/mm at the wheel
  double side_load_n = 0.0;     // W per side (set from the Polibot geometry)
  double track_length_m = 0.0;  // L_nom; calibrate_track_length() sets it
};

struct XShapedSolution {
  double x_g_m = 0.0, z_g_m = 0.0, theta_rad = 0.0;
  std::array<double, 4> length_m{};
  std::array<double, 4> normal_n{};
  double tension_n = 0.0;
  int n_contact = 0;
  double sigma_n = 0.0;  // Eq. 4.1
  double residual_norm = 0.0;
  bool converged = false;
};

class XShapedModel {
 public:
  using Vector = Eigen::Matrix<double, 12, 1>;
  explicit XShapedModel(const XShapedParams& p) : p_(p) {}
  const XShapedParams& params() const { return p_; }
  // Sets L_nom so that the flat-ground tension equals `tension_n` (the thesis matches the
  // initial tension of both robots). Returns false if it cannot solve.
  bool calibrate_track_length(double tension_n);
  bool residual(const Vector& x, const TerrainProfile& terrain, double x_cp_m, Vector& r,
                bool fix_tension = false, double tension_n = 0.0) const;
  XShapedSolution solve(const TerrainProfile& terrain, double x_cp_m, const Vector* start,
                        Vector* solution_out = nullptr) const;
  Vector initial_guess() const;

 private:
  XShapedParams p_;
};

}  // namespace polibot::suspension
