#pragma once
// The validation scenarios of thesis section 4.2.1 (Tables 4.7-4.9), shared by the tool and the
// tests: static baseline on flat ground, added payload (CoG unchanged), and an obstacle under W3
// or under W6 (a flat-topped block, narrower than the W5-W6 spacing so only that wheel is on it).
#include <string>

#include "polibot/suspension/geometry.hpp"
#include "polibot/suspension/model.hpp"

namespace polibot::suspension {

struct ValidationScenarios {
  SuspensionSolution baseline, payload, obstacle_w3, obstacle_w6;
  bool all_ok() const {
    return baseline.ok() && payload.ok() && obstacle_w3.ok() && obstacle_w6.ok();
  }
};

// payload_kg: added mass (continuation in load from the baseline); obstacle_m: block height.
ValidationScenarios run_validation_scenarios(const PolibotGeometry& g, double payload_kg,
                                             double obstacle_m);

// The experiment inputs (payload mass, obstacle height) as named by thesis-reference.json's
// table keys ("table_4_8_payload_<N>kg", "table_4_9_obstacle_<N>mm"), so that no thesis number
// is retyped in code. Throws std::runtime_error if the keys are not there.
void validation_inputs_from_reference(const std::string& json_path, double& payload_kg,
                                      double& obstacle_m);

}  // namespace polibot::suspension
