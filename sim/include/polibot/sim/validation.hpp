#pragma once
// Validation against the thesis (issue 3 item 7): runs the thesis scenarios (static, bump 0.55,
// ditch 0.1, step 0.5, ISO F 0.5, strips 0.1 / 0.2) with the suspension unlocked and locked in
// lockstep, computes the thesis metrics from the hull CoG motion sampled at the IMU rate (100 Hz
// velocity differences, the signal an on-board IMU gives) inside a window around the obstacle,
// and writes them side by side with the thesis values read at run time from
// thesis-reference.json. Metric windows and definitions: validation.cpp.
#include <string>

namespace polibot::sim {

struct ValidationOptions {
  std::string scenario_dir;    // folder with bump.yaml, ditch.yaml, ...
  std::string params_path;     // polibot_sim.yaml
  std::string reference_json;  // thesis-reference.json
  bool reduced = false;        // shorter ISO / strips runs (for make test)
  bool verbose = true;         // print the table to stdout
};

// Returns the JSON document (also the table on stdout when verbose). Throws on missing files.
std::string run_validation(const ValidationOptions& options);

}  // namespace polibot::sim
