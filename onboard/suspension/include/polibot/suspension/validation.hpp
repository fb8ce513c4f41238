#pragma once
// The validation scenarios of thesis section 4.2.1 (Tables 4.7-4.9), shared by the tool and the
// tests: static baseline on flat ground, added payload (CoG unchanged), and an obstacle under W3
// or under W6 (a flat-topped block, narrower than the W5-W6 spacing so only that wheel is on it).
#include "polibot/suspension/geometry.hpp"
#include "polibot/suspension/model.hpp"

namespace polibot::suspension {

struct ValidationScenarios {
  SuspensionSolution baseline, payload, obstacle_w3, obstacle_w6;
  bool all_ok() const { return baseline.ok() && payload.ok() && obstacle_w3.ok() && obstacle_w6.ok(); }
};

// payload_kg: added mass (continuation in load from the baseline); obstacle_m: block height.
ValidationScenarios run_validation_scenarios(const PolibotGeometry& g, double payload_kg,
                                             double obstacle_m);

}  // namespace polibot::suspension
