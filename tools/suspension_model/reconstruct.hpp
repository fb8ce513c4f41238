#pragma once
// Reconstruction of the Fig. A.1 dimensions (not in the thesis text) from the stated ones and the
// measured baseline configuration (Table 4.7, real robot). See polibot_geometry.yaml.
#include <string>

#include "polibot/suspension/geometry.hpp"

namespace polibot::suspension_tool {

// The design choices of polibot_geometry.yaml (idler radius and pretension are read from the
// geometry file itself).
struct DesignChoices {
  double bogie_hinge_depth_mm = 178.7;  // d3+d4+d5
  double arm_hinge_depth_mm = 126.4;    // d3+d4 (D and E)
  double fsa_hinge_ahead_mm = 222.5;    // d1+d2
  double alpha3_deg = 57.7;
  double d1_mm = 145.4;
  double d3_mm = 24.3;
  double d14_mm = 63.9;
  double alpha2_deg = 28.2;
  double bogie_load_share = 0.528;  // (N4+N5)/W at the calibration point
};

// Starts from `base` (stated values, springs, radii, calibration block), closes the loops at the
// calibration configuration and solves d7, d8, d10, d12 with the model's own equilibrium.
// Throws std::runtime_error when it cannot.
suspension::PolibotGeometry reconstruct(const suspension::PolibotGeometry& base,
                                        const DesignChoices& design);
// The dimensions/angles blocks of the YAML file for a geometry (mm, deg).
std::string geometry_yaml_blocks(const suspension::PolibotGeometry& g);

}  // namespace polibot::suspension_tool
