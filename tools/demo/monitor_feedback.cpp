// Terrain feedback in polibot-demo-monitor (issue 19): every replan the planner reported, the
// simulator's truth of what the rover drove on (metres on sand, sinkage, track slip, longest
// stall) and the motor energy from the candump log (the report's marks: monitor_report.cpp).
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "monitor.hpp"
#include "polibot/can/polibot_codec.hpp"
#include "polibot/can_bus/can_transport.hpp"

namespace polibot::demo {

namespace {
const char* kMaterialNames[] = {"paved", "gravel", "sand"};
const char* kReasonNames[] = {
    "NONE",         "GOAL_UNREACHABLE", "START_IN_OBSTACLE", "GOAL_IN_OBSTACLE", "OFF_MAP",
    "NEW_OBSTACLE", "COST_INCREASE",    "SOLVER_FAILED",     "NO_POSE"};

// The planner's terrain replan detail: "... remaining cost A -> B (+C), new path D; ...".
void parse_costs(const std::string& detail, double& before, double& after, double& fresh) {
  before = after = fresh = NAN;
  const size_t at = detail.find("remaining cost ");
  if (at != std::string::npos)
    std::sscanf(detail.c_str() + at, "remaining cost %lf -> %lf (%*f), new path %lf", &before,
                &after, &fresh);
}
}  // namespace

EnergyResult motor_energy(const std::string& path) {
  EnergyResult e;
  std::FILE* f = std::fopen(path.c_str(), "r");
  if (!f) return e;
  can::Decoder dec;
  can::DecodedFrame d{};
  double last_t[2] = {-1, -1}, last_p[2] = {0, 0};
  char line[512];
  while (std::fgets(line, sizeof line, f)) {
    can::CanFrame fr{};
    if (!can_bus::parse_candump_line(line, fr)) continue;
    if ((fr.id & ~1u) != can::kIdMcStatus2Left) continue;
    if (dec.decode(fr, d) != can::Reject::None) {
      ++e.rejected;
      continue;
    }
    const int s = d.status2.side == can::Side::Left ? 0 : 1;
    const double t = fr.timestamp_us * 1e-6;
    if (last_t[s] >= 0) e.joules += last_p[s] * std::clamp(t - last_t[s], 0.0, 0.1);
    last_t[s] = t;
    last_p[s] = d.status2.bus_voltage_v * d.status2.pwm_duty * d.status2.current_a;
    ++e.frames;
  }
  std::fclose(f);
  e.ok = e.frames > 0;
  return e;
}

// Simulator truth of what the rover drove on, against the previous truth_ (checked input).
void Monitor::record_terrain_truth(const sim_ground_truth_t& m) {
  const double step = have_truth_ ? m.distance_travelled_m - truth_.distance_travelled_m : 0.0;
  if (step > 0 && (m.material[0] == 2 || m.material[1] == 2)) sand_m_ += step;
  const double z = std::max(m.sinkage_m[0], m.sinkage_m[1]);
  sink_sum_ += z;
  sink_peak_ = std::max(sink_peak_, z);
  ++sink_n_;
  // Straight driving (as the odometry score: |r| < 0.05 rad/s, over 0.1 m/s): there the
  // simulator's slip 1 - v/u is the longitudinal track slip (turning on the spot, u ~ 0).
  const double speed = std::hypot(m.pose.velocity_m_s[0], m.pose.velocity_m_s[1]);
  if (step > 1e-4 && speed > 0.1 && std::fabs(m.pose.angular_velocity_rad_s[2]) < 0.05) {
    const double sl = 0.5 * (std::fabs(m.slip[0]) + std::fabs(m.slip[1]));
    slip_truth_sum_ += sl;
    slip_truth_peak_ = std::max(slip_truth_peak_, sl);
    ++slip_truth_n_;
  }
  // Stall: the planner driving while the rover stays within 0.5 m.
  const bool driving = have_status_ && (status_.state == planner_status_t::STATE_DRIVING ||
                                        status_.state == planner_status_t::STATE_REPLANNING);
  const double x = m.pose.position_m[0], y = m.pose.position_m[1];
  if (!driving || stall_t0_ < 0 || std::hypot(x - stall_x_, y - stall_y_) > 0.5) {
    stall_t0_ = driving ? m.utime : -1;
    stall_x_ = x;
    stall_y_ = y;
  } else {
    max_stall_s_ = std::max(max_stall_s_, (m.utime - stall_t0_) * 1e-6);
  }
}

void Monitor::record_replan(const planner_status_t& m) {
  if (!have_status_ || m.n_replans <= status_.n_replans) return;
  if (replans_.size() >= kMaxReplanEvents) {
    ++replans_dropped_;
    return;
  }
  replans_.push_back({have_truth_ && t0_ >= 0 ? (truth_.utime - t0_) * 1e-6 : 0.0,
                      have_truth_ ? truth_.pose.position_m[0] : 0.0,
                      have_truth_ ? truth_.pose.position_m[1] : 0.0, m.reason, m.reason_detail});
}

void Monitor::record_felt(const terrain_class_t& m) {
  if (!have_truth_) return;
  if (felt_.size() >= kMaxFeltPoints) {
    ++felt_dropped_;
    return;
  }
  int mat = -1;
  for (int k = 0; k < 3; ++k)
    if (m.class_name == kMaterialNames[k]) mat = k;
  felt_.push_back({truth_.pose.position_m[0], truth_.pose.position_m[1], mat});
}

void Monitor::summary_feedback(JsonWriter& j) const {
  j.begin_array("replan_events");
  for (const ReplanEvent& e : replans_) {
    double before, after, fresh;
    parse_costs(e.detail, before, after, fresh);
    j.begin_item()
        .field("t_s", e.t_s)
        .field("x_m", e.x)
        .field("y_m", e.y)
        .field("reason", e.reason >= 0 && e.reason <= 8 ? kReasonNames[e.reason] : "?")
        .field("cost_before", before)
        .field("cost_after_felt", after)
        .field("cost_new_path", fresh)
        .field("detail", e.detail)
        .end();
  }
  j.end_array();
  j.field("replan_events_dropped", replans_dropped_);
  // Stuck: the goal not reached, or the planner driving for 60 s without 0.5 m of progress.
  const bool stuck = !reached() || max_stall_s_ >= 60.0;
  j.begin("terrain_truth")
      .field("metres_on_sand", sand_m_)
      .field("mean_sinkage_m", sink_n_ ? sink_sum_ / sink_n_ : 0.0)
      .field("peak_sinkage_m", sink_peak_)
      .field("mean_track_slip", slip_truth_n_ ? slip_truth_sum_ / slip_truth_n_ : 0.0)
      .field("peak_track_slip", slip_truth_peak_)
      .field("longest_stall_s", max_stall_s_)
      .field("stuck", stuck)
      .end();
  if (energy_.ok)
    j.begin("motor_energy")
        .field("joules", energy_.joules)
        .field("wh", energy_.joules / 3600.0)
        .field("frames", energy_.frames)
        .field("rejected_frames", energy_.rejected)
        .end();
}

}  // namespace polibot::demo
