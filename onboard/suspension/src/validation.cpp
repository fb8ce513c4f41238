#include "polibot/suspension/validation.hpp"

#include <yaml-cpp/yaml.h>

#include <regex>
#include <stdexcept>

namespace polibot::suspension {

ValidationScenarios run_validation_scenarios(const PolibotGeometry& g, double payload_kg,
                                             double obstacle_m) {
  SuspensionModel m(g);
  FlatTerrain flat;
  ModelInputs in;
  in.terrain = &flat;
  ValidationScenarios s;
  s.baseline = m.solve(in);
  const ModelVector xb = SuspensionModel::pack(s.baseline);
  {
    ModelVector x = xb;
    const int steps = 8;
    for (int k = 1; k <= steps; ++k) {
      ModelInputs ip = in;
      ip.side_load_n = 0.5 * (g.mass_kg + payload_kg * k / steps) * g.gravity_m_s2;
      s.payload = m.solve(ip, &x);
      if (!s.payload.ok()) break;
      x = SuspensionModel::pack(s.payload);
    }
  }
  const ThesisPoints pb = thesis_frame_points(g, s.baseline.config);
  const double half = 0.5 * (pb[kPointM].x - pb[kPointI].x);
  const BoxObstacleTerrain under_w3(-half, half, obstacle_m);
  ModelInputs i3 = in;
  i3.terrain = &under_w3;
  s.obstacle_w3 = m.solve(i3, &xb);
  const BoxObstacleTerrain under_w6(pb[kPointM].x - half, pb[kPointM].x + half, obstacle_m);
  ModelInputs i6 = in;
  i6.terrain = &under_w6;
  s.obstacle_w6 = m.solve(i6, &xb);
  return s;
}

void validation_inputs_from_reference(const std::string& json_path, double& payload_kg,
                                      double& obstacle_m) {
  const YAML::Node ref = YAML::LoadFile(json_path);
  bool have_payload = false, have_obstacle = false;
  const std::regex payload("table_4_8_payload_([0-9.]+)kg"),
      obstacle("table_4_9_obstacle_([0-9.]+)mm");
  for (const auto& kv : ref) {
    const std::string key = kv.first.as<std::string>();
    std::smatch m;
    if (std::regex_match(key, m, payload)) {
      payload_kg = std::stod(m[1]);
      have_payload = true;
    } else if (std::regex_match(key, m, obstacle)) {
      obstacle_m = 1e-3 * std::stod(m[1]);
      have_obstacle = true;
    }
  }
  if (!have_payload || !have_obstacle)
    throw std::runtime_error(json_path +
                             ": no table_4_8_payload_<N>kg / table_4_9_obstacle_<N>mm keys");
}

}  // namespace polibot::suspension
