// The onboard nodes' on_lcm / on_can / step fed with fuzzed message sequences: poses (NaN, inf,
// 1e20 yaw, off the map), terrain patches (absurd sizes, resolutions, heights) and patch deltas
// (on the last patch or not, any shift, runs and heights), terrain classes,
// raw bytes on every channel, CAN frames, and steps with irregular time advances. The nodes are
// built once (the planner on a small synthetic map) and keep their state from input to input.
// Invariants: nothing crashes or hangs, and the planner's status and commands stay finite.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <polibot/pose_t.hpp>
#include <polibot/terrain_class_t.hpp>
#include <polibot/terrain_patch_delta_t.hpp>
#include <polibot/terrain_patch_t.hpp>
#include <vector>

#include "fuzz_util.hpp"
#include "polibot/core/params.hpp"
#include "polibot/core/world.hpp"
#include "polibot/maps/mars_terrain.hpp"
#include "polibot/msgs/channels.hpp"
#include "polibot/planner/planner_node.hpp"
#include "polibot/proprio/proprio_node.hpp"
#include "polibot/suspension/suspension_node.hpp"

namespace {
using namespace polibot;

class NullLcm final : public core::MessageSink {
 public:
  void publish_raw(const char*, const uint8_t*, int, int64_t) override {}
};
class NullCan final : public core::CanSink {
 public:
  bool send(const can::CanFrame&) override { return true; }
};

struct Rig {
  std::unique_ptr<planner::PlannerNode> planner;
  std::unique_ptr<proprio::ProprioNode> prop;
  std::unique_ptr<suspension::SuspensionNode> susp;
  NullLcm lcm;
  NullCan can;
  core::NodeOutputs out{lcm, can};
  std::unique_ptr<terrain_patch_t> patch = std::make_unique<terrain_patch_t>();
  std::unique_ptr<terrain_patch_delta_t> delta = std::make_unique<terrain_patch_delta_t>();
  int64_t last_patch_utime = 0;  // of the last patch or delta sent
  std::vector<uint8_t> buf = std::vector<uint8_t>(200000);
  int64_t t = 1000000;
  double goal[2] = {0, 0};
};

Rig& rig() {
  static Rig* r = [] {
    auto* g = new Rig;
    const std::string dir = "/tmp/polibot_fuzz_nodes_" + std::to_string(getpid());
    std::filesystem::create_directories(dir);
    maps::MarsTerrainParams p;
    p.seed = 3;
    p.size_m = 40;
    p.min_start_goal_m = 20;
    p.max_start_goal_m = 30;
    p.blocking_crater_radius_m = 4;
    p.crater_radius_max_m = 4;
    p.n_craters = 2;
    p.n_rock_fields = 1;
    const maps::MarsTerrain t = maps::generate_mars_scenario(p);
    maps::save_dtm_geotiff(t.dtm, dir + "/dtm.tif");
    g->goal[0] = t.goal_m[0];
    g->goal[1] = t.goal_m[1];
    const std::string yaml = "map: {dtm: " + dir + "/dtm.tif, downsample: 2}\ngoal_m: [" +
                             std::to_string(t.goal_m[0]) + ", " + std::to_string(t.goal_m[1]) +
                             "]\nhapf: {weights: [0.25, 0.25, 0.25, 0.25], n_headings: 4}\n"
                             "local: {window_m: 10}\ndrive: {}\nreplan: {min_interval_s: 0.5}\n";
    const core::World world = core::load_world(core::default_world_path());
    auto pr = core::ParamReader::from_string(yaml, "fuzz_planner.yaml");
    g->planner = std::make_unique<planner::PlannerNode>(planner::read_planner_config(pr, world));
    proprio::ProprioConfig pc =
        proprio::load_proprio_params(POLIBOT_SOURCE_DIR "/onboard/proprio/params/proprio.yaml");
    pc.model_path.clear();
    g->prop = std::make_unique<proprio::ProprioNode>(pc, std::nullopt);
    auto sr = core::ParamReader::from_file(POLIBOT_SOURCE_DIR
                                           "/onboard/suspension/params/suspension.yaml");
    g->susp =
        std::make_unique<suspension::SuspensionNode>(suspension::read_suspension_params(sr, world));
    return g;
  }();
  return *r;
}

template <class M>
int encode(Rig& r, const M& m) {
  const int n = m.getEncodedSize();
  if (n > static_cast<int>(r.buf.size())) return -1;
  return m.encode(r.buf.data(), 0, n);
}

void lcm_to_all(Rig& r, const char* ch, int n) {
  if (n < 0) return;
  r.planner->on_lcm(ch, r.buf.data(), n, r.t);
  r.susp->on_lcm(ch, r.buf.data(), n, r.t);
}

void check_planner(const planner::PlannerNode& p) {
  const planner_status_t& s = p.status();
  if (!std::isfinite(s.distance_to_goal_m) || !std::isfinite(s.commanded_v_m_s) ||
      !std::isfinite(s.commanded_omega_rad_s) || !std::isfinite(s.path_remaining_m))
    __builtin_trap();
}
}  // namespace

// The nodes are built before fuzzing starts (the suspension's sinkage tables take seconds under
// ASan, which must not count against the first input's timeout).
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  rig();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  Rig& r = rig();
  fuzz::Bytes in(data, size);
  int steps = 0;
  static const char* const kNames[] = {"sand", "gravel", "paved", "unknown", "", "regolith x"};
  static const char* const kChannels[] = {msgs::kPose, msgs::kTerrainPatch, msgs::kTerrain,
                                          msgs::kClock, msgs::kTerrainPatchDelta};
  while (!in.empty() && steps < 12) {
    switch (in.u8() % 7) {
      case 0: {  // pose near the map, or anything
        pose_t p{};
        p.utime = r.t;
        const bool near = in.u8() & 1;
        p.position_m[0] = near ? r.goal[0] + in.number(0.01) : in.number(1.0);
        p.position_m[1] = near ? r.goal[1] + in.number(0.01) : in.number(1.0);
        p.position_m[2] = in.number(0.01);
        for (double& a : p.rpy_rad) a = in.number(0.001);
        p.orientation[0] = 1;
        lcm_to_all(r, msgs::kPose, encode(r, p));
        break;
      }
      case 1: {  // terrain patch
        terrain_patch_t& m = *r.patch;
        m.utime = r.t;
        m.origin_m[0] = in.number(0.01);
        m.origin_m[1] = in.number(0.01);
        m.resolution_m = in.number(0.001);
        m.rows = static_cast<int16_t>(in.get<int16_t>() % 200);
        m.cols = static_cast<int16_t>(in.get<int16_t>() % 200);
        const float base = static_cast<float>(in.number(0.01));
        const uint8_t pattern = in.u8();
        for (int i = 0; i < terrain_patch_t::MAX_CELLS; ++i)
          for (int j = 0; j < terrain_patch_t::MAX_CELLS; ++j)
            m.height_m[i][j] = ((i * 7 + j * 3) & pattern) ? base : 0.01f * (i + j);
        lcm_to_all(r, msgs::kTerrainPatch, encode(r, m));
        r.last_patch_utime = m.utime;
        break;
      }
      case 6: {  // terrain patch delta: on the last patch (often) or anything
        terrain_patch_delta_t& d = *r.delta;
        const uint8_t k = in.u8();
        d.base_utime = (k & 1) ? r.last_patch_utime : in.get<int64_t>();
        d.utime = (k & 2) ? d.base_utime + 1 + in.u8() : in.get<int64_t>();
        const terrain_patch_t& p = *r.patch;
        d.resolution_m = (k & 4) ? p.resolution_m : in.number(0.001);
        d.rows = (k & 8) ? p.rows : static_cast<int16_t>(in.get<int16_t>() % 200);
        d.cols = (k & 8) ? p.cols : static_cast<int16_t>(in.get<int16_t>() % 200);
        d.shift_rows = static_cast<int16_t>(static_cast<int8_t>(in.u8()));
        d.shift_cols = static_cast<int16_t>(static_cast<int8_t>(in.u8()));
        d.origin_m[0] = (k & 16) ? p.origin_m[0] + d.shift_cols * p.resolution_m : in.number(0.01);
        d.origin_m[1] = (k & 16) ? p.origin_m[1] + d.shift_rows * p.resolution_m : in.number(0.01);
        d.n_runs = in.u8() % 8;
        d.run_start.resize(d.n_runs);
        d.run_length.resize(d.n_runs);
        int32_t sum = 0, at = 0;
        for (int i = 0; i < d.n_runs; ++i) {
          at += (k & 32) ? in.u8() : in.get<int16_t>();
          d.run_start[i] = at;
          d.run_length[i] = (k & 64) ? 1 + in.u8() % 40 : in.get<int16_t>();
          at += d.run_length[i];
          sum += d.run_length[i];
        }
        d.n_values = (k & 128) ? std::clamp(sum, 0, 2000) : in.u8() * 8;
        d.height_m.resize(d.n_values);
        for (float& h : d.height_m) h = (in.u8() & 3) ? 0.01f * in.u8() : in.get<float>();
        lcm_to_all(r, msgs::kTerrainPatchDelta, encode(r, d));
        r.last_patch_utime = d.utime;
        break;
      }
      case 2: {  // terrain class
        terrain_class_t c{};
        c.utime = r.t;
        c.class_id = static_cast<int8_t>(in.u8());
        c.class_name = kNames[in.u8() % 6];
        c.difficulty = static_cast<int8_t>(in.u8() % 5 - 1);
        c.confidence = in.number(0.01);
        lcm_to_all(r, msgs::kTerrain, encode(r, c));
        break;
      }
      case 3: {  // raw bytes on a channel
        const char* ch = kChannels[in.u8() % 5];
        const size_t n = std::min<size_t>(in.u8() * 4u, in.left());
        for (size_t i = 0; i < n; ++i) r.buf[i] = in.u8();
        lcm_to_all(r, ch, static_cast<int>(n));
        break;
      }
      case 4: {  // a CAN frame for proprio
        can::CanFrame f{};
        f.id = 0x100 + in.u8();
        f.dlc = in.u8() % 10;
        for (auto& b : f.data) b = in.u8();
        if (in.u8() & 1) f.data[7] = can::frame_checksum(f.id, f.data);
        f.timestamp_us = r.t;
        r.prop->on_can(f);
        break;
      }
      default: {  // step every node after an irregular time advance
        const uint8_t k = in.u8();
        r.t += k < 200 ? 100000 : static_cast<int64_t>(in.get<uint16_t>()) * 100000;
        r.planner->step(r.t, r.out);
        r.susp->step(r.t, r.out);
        r.prop->step(r.t, r.out);
        check_planner(*r.planner);
        ++steps;
      }
    }
  }
  return 0;
}
