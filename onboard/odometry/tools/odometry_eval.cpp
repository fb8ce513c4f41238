// polibot-odometry-eval: runs the OdometryNode offline on a recorded run (candump log of the CAN
// bus + LCM log with POLIBOT_SIM_TRUTH) and scores it, and the two baselines it integrates (plain
// encoder odometry; encoder distance + gyro heading), against the simulator's truth.
//
//   polibot-odometry-eval --candump can.log --lcm-log polibot.lcmlog [--params FILE]
//       [--fix-rate HZ --fix-noise M --seed N] [--logged-fixes] [--json OUT]
//
// Initial pose: the truth at the node's first step is given as one "surveyed" fix (the same as the
// demo's start-up fix). --fix-rate adds synthetic fixes of the truth with Gaussian noise (seeded)
// at that rate; --logged-fixes uses the POLIBOT_POSE_FIX messages of the LCM log instead.
// Metrics (horizontal position error e = |p_est - p_true| after initialisation): final, RMSE, max,
// drift = final / distance travelled (truth) x 100; slip RMSE against the truth's per-track slip on
// straight driving (|r| < 0.05 rad/s, |u| > 0.05 m/s), where the simulator's slip definition
// (1 - v_hull / u) equals Eqs. 3.70-3.71.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <lcm/lcm-cpp.hpp>
#include <polibot/odometry_state_t.hpp>
#include <polibot/pose_fix_t.hpp>
#include <polibot/sim_ground_truth_t.hpp>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "polibot/can_bus/can_transport.hpp"
#include "polibot/core/node.hpp"
#include "polibot/core/resources.hpp"
#include "polibot/msgs/channels.hpp"
#include "polibot/odometry/odometry_node.hpp"

using namespace polibot;

namespace {

struct Truth {
  int64_t t;
  double x, y, yaw, slip[2], dist, yaw_rate;
};

struct Score {
  double sum2 = 0, max = 0, final = 0;
  int64_t n = 0;
  void add(double e) {
    sum2 += e * e;
    max = std::max(max, e);
    final = e;
    ++n;
  }
  double rmse() const { return n ? std::sqrt(sum2 / n) : 0.0; }
};

class ScoringSink final : public core::MessageSink {
 public:
  explicit ScoringSink(const std::vector<Truth>& truth) : truth_(truth) {}
  void publish_raw(const char* channel, const uint8_t* data, int size, int64_t utime) override {
    if (std::strcmp(channel, polibot::msgs::kOdometry) != 0) return;
    odometry_state_t m{};
    if (m.decode(data, 0, size) != size) return;
    last_status = m.status;
    last = m;
    if (m.status == odometry_state_t::STATUS_INITIALIZING) return;
    while (i_ + 1 < truth_.size() && truth_[i_ + 1].t <= utime) ++i_;
    const Truth& t = truth_[i_];
    if (std::llabs(t.t - utime) > 20000) return;
    if (d0 < 0) d0 = t.dist;
    distance = t.dist - d0;
    filter.add(std::hypot(m.position_m[0] - t.x, m.position_m[1] - t.y));
    encoder.add(std::hypot(m.encoder_pose[0] - t.x, m.encoder_pose[1] - t.y));
    encoder_gyro.add(std::hypot(m.encoder_gyro_pose[0] - t.x, m.encoder_gyro_pose[1] - t.y));
    final_yaw_err = std::remainder(m.rpy_rad[2] - t.yaw, 2 * M_PI);
    if (std::abs(t.yaw_rate) < 0.05) {
      for (int s = 0; s < 2; ++s) {
        if (std::abs(m.track_speed_m_s[s]) < 0.05) continue;
        const double e = m.slip[s] - t.slip[s];
        slip_sum2 += e * e;
        ++slip_n;
      }
    }
    hazard_raised = m.hazard_raised;
    if (csv && (csv_n_++ % 5) == 0)
      std::fprintf(csv,
                   "%.2f,%.3f,%.3f,%.4f,%.3f,%.3f,%.3f,%.3f,%.4f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%."
                   "3f,%d,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f\n",
                   utime * 1e-6, t.x, t.y, t.yaw, t.slip[0], t.slip[1], m.position_m[0],
                   m.position_m[1], m.rpy_rad[2], m.slip[0], m.slip[1], m.encoder_pose[0],
                   m.encoder_pose[1], m.encoder_gyro_pose[0], m.encoder_gyro_pose[1], t.dist,
                   m.immobilized, m.speed_m_s, m.accel_m_s2, m.rpy_rad[1], m.accel_bias_x_m_s2,
                   m.track_speed_m_s[0], m.track_speed_m_s[1]);
  }
  FILE* csv = nullptr;
  int64_t csv_n_ = 0;
  Score filter, encoder, encoder_gyro;
  double distance = 0, d0 = -1, final_yaw_err = 0, slip_sum2 = 0;
  int64_t slip_n = 0, hazard_raised = 0;
  int last_status = -1;
  odometry_state_t last;

 private:
  const std::vector<Truth>& truth_;
  size_t i_ = 0;
};

class NullCan final : public core::CanSink {
 public:
  bool send(const can::CanFrame&) override { return true; }
};

int usage() {
  std::fprintf(stderr,
               "usage: polibot-odometry-eval --candump FILE --lcm-log FILE [--params FILE]\n"
               "           [--fix-rate HZ] [--fix-noise M] [--seed N] [--logged-fixes] [--json F] "
               "[--csv F] [--until S]\n");
  return 2;
}

std::vector<uint8_t> encode_fix(const pose_fix_t& f) {
  std::vector<uint8_t> b(f.getEncodedSize());
  f.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}

struct Options {
  std::string candump, lcm_log, params, json, csv_path;
  double fix_rate = 0, fix_noise = 0.5, until_s = -1;
  uint64_t seed = 1;
  bool logged_fixes = false;
};

// Returns false on a usage error.
bool parse_args(int argc, char** argv, Options& o) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) throw std::runtime_error(a + ": missing value");
      return argv[++i];
    };
    if (a == "--candump")
      o.candump = next();
    else if (a == "--lcm-log")
      o.lcm_log = next();
    else if (a == "--params")
      o.params = next();
    else if (a == "--fix-rate")
      o.fix_rate = std::stod(next());
    else if (a == "--fix-noise")
      o.fix_noise = std::stod(next());
    else if (a == "--seed")
      o.seed = std::stoull(next());
    else if (a == "--logged-fixes")
      o.logged_fixes = true;
    else if (a == "--json")
      o.json = next();
    else if (a == "--csv")
      o.csv_path = next();
    else if (a == "--until")
      o.until_s = std::stod(next());
    else
      return false;
  }
  if (o.candump.empty() || o.lcm_log.empty()) return false;
  if (o.params.empty()) o.params = core::find_config("odometry.yaml");
  return true;
}

using LoggedFixes = std::vector<std::pair<int64_t, std::vector<uint8_t>>>;

// The truth (and, with --logged-fixes, the POLIBOT_POSE_FIX messages) of the LCM log.
std::vector<Truth> read_truth(const Options& o, LoggedFixes& logged) {
  std::vector<Truth> truth;
  lcm::LogFile log(o.lcm_log, "r");
  if (!log.good()) throw std::runtime_error("cannot read " + o.lcm_log);
  sim_ground_truth_t m{};
  while (const lcm::LogEvent* ev = log.readNextEvent()) {
    if (ev->channel == polibot::msgs::kSimTruth && m.decode(ev->data, 0, ev->datalen) > 0) {
      truth.push_back({m.utime,
                       m.pose.position_m[0],
                       m.pose.position_m[1],
                       m.pose.rpy_rad[2],
                       {m.slip[0], m.slip[1]},
                       m.distance_travelled_m,
                       m.pose.angular_velocity_rad_s[2]});
    } else if (o.logged_fixes && ev->channel == polibot::msgs::kPoseFix) {
      const auto* d = static_cast<const uint8_t*>(ev->data);
      pose_fix_t f{};
      if (f.decode(d, 0, ev->datalen) > 0) logged.push_back({f.utime, {d, d + ev->datalen}});
    }
  }
  if (truth.empty()) throw std::runtime_error(o.lcm_log + ": no POLIBOT_SIM_TRUTH");
  return truth;
}

std::vector<can::CanFrame> read_frames(const std::string& candump) {
  std::vector<can::CanFrame> frames;
  auto in = can_bus::open_can_transport("candump:" + candump);
  can::CanFrame f{};
  int n;
  while ((n = in->receive(&f, 1, 0)) >= 0)
    if (n == 1) frames.push_back(f);
  if (frames.empty()) throw std::runtime_error(candump + ": no frames");
  return frames;
}

// The fixes the node gets: the surveyed start (until the filter is initialised), then the logged
// fixes or synthetic ones (truth + seeded Gaussian noise at fix_rate).
class FixFeeder {
 public:
  FixFeeder(const Options& o, const std::vector<Truth>& truth, const LoggedFixes& logged)
      : o_(o), truth_(truth), logged_(logged), rng_(o.seed) {}
  void feed(odometry::OdometryNode& node, int64_t tick) {
    pose_fix_t fix{};
    fix.source = pose_fix_t::SOURCE_SIMULATOR;
    if (!initial_sent_) {  // the surveyed start
      const Truth& t = truth_at(tick);
      fix.utime = tick;
      fix.position_m[0] = t.x;
      fix.position_m[1] = t.y;
      fix.yaw_rad = t.yaw;
      fix.has_yaw = 1;
      fix.covariance[0][0] = fix.covariance[1][1] = 1e-4;
      fix.covariance[2][2] = 1e-6;
      fix.source = pose_fix_t::SOURCE_SURVEYED;
      send(node, fix, tick);
      if (node.filter().initialized()) initial_sent_ = true;
    } else if (o_.logged_fixes) {
      while (li_ < logged_.size() && logged_[li_].first <= tick) {
        node.on_lcm(polibot::msgs::kPoseFix, logged_[li_].second.data(),
                    static_cast<int>(logged_[li_].second.size()), tick);
        ++li_;
      }
    } else if (o_.fix_rate > 0 && tick >= next_fix_) {
      next_fix_ = (next_fix_ < 0 ? tick : next_fix_) + static_cast<int64_t>(1e6 / o_.fix_rate);
      const Truth& t = truth_at(tick);
      fix.utime = tick;
      fix.position_m[0] = t.x + o_.fix_noise * normal_(rng_);
      fix.position_m[1] = t.y + o_.fix_noise * normal_(rng_);
      fix.covariance[0][0] = fix.covariance[1][1] = o_.fix_noise * o_.fix_noise;
      fix.covariance[2][2] = 1.0;
      send(node, fix, tick);
    }
  }

 private:
  static void send(odometry::OdometryNode& node, const pose_fix_t& fix, int64_t tick) {
    const auto b = encode_fix(fix);
    node.on_lcm(polibot::msgs::kPoseFix, b.data(), static_cast<int>(b.size()), tick);
  }
  const Truth& truth_at(int64_t t) const {
    size_t lo = 0, hi = truth_.size() - 1;
    while (lo < hi) {
      const size_t mid = (lo + hi + 1) / 2;
      if (truth_[mid].t <= t)
        lo = mid;
      else
        hi = mid - 1;
    }
    return truth_[lo];
  }
  const Options& o_;
  const std::vector<Truth>& truth_;
  const LoggedFixes& logged_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0, 1};
  size_t li_ = 0;
  bool initial_sent_ = false;
  int64_t next_fix_ = -1;
};

// Steps the node over the frames (on the node period) with the fixes; the sink scores it.
void run(const Options& o, const std::vector<can::CanFrame>& frames, FixFeeder& fixes,
         odometry::OdometryNode& node, ScoringSink& sink) {
  NullCan can_sink;
  core::NodeOutputs out{sink, can_sink};
  const int64_t period = node.period_us();
  int64_t tick = (frames.front().timestamp_us / period + 1) * period;
  size_t fi = 0;
  while (fi < frames.size() && (o.until_s < 0 || tick <= static_cast<int64_t>(o.until_s * 1e6))) {
    while (fi < frames.size() && frames[fi].timestamp_us <= tick) node.on_can(frames[fi++]);
    fixes.feed(node, tick);
    node.step(tick, out);
    tick += period;
  }
}

void report(const Options& o, const ScoringSink& sink) {
  const double d = sink.distance;
  auto pct = [&](const Score& s) { return d > 0 ? 100.0 * s.final / d : 0.0; };
  const double slip_rmse = sink.slip_n ? std::sqrt(sink.slip_sum2 / sink.slip_n) : 0.0;
  std::printf("distance travelled (truth, after init): %.1f m; fixes: %s\n", d,
              o.logged_fixes ? "logged" : (o.fix_rate > 0 ? "synthetic" : "none (start only)"));
  std::printf("%-16s %10s %9s %9s %9s\n", "estimator", "final_m", "drift_%", "rmse_m", "max_m");
  const std::pair<const char*, const Score*> rows[3] = {
      {"encoder", &sink.encoder}, {"encoder+gyro", &sink.encoder_gyro}, {"filter", &sink.filter}};
  for (const auto& r : rows)
    std::printf("%-16s %10.3f %9.2f %9.3f %9.3f\n", r.first, r.second->final, pct(*r.second),
                r.second->rmse(), r.second->max);
  const odometry_state_t& L = sink.last;
  std::printf(
      "filter: final yaw error %.4f rad; slip RMSE (straight, %lld samples) %.3f; fixes "
      "fused %lld gated %lld; hazard raised %lld\n",
      sink.final_yaw_err, static_cast<long long>(sink.slip_n), slip_rmse,
      static_cast<long long>(L.fused[3]), static_cast<long long>(L.gated[3]),
      static_cast<long long>(sink.hazard_raised));
  if (o.json.empty()) return;
  std::ofstream j(o.json);
  j << "{\"distance_m\": " << d << ", \"slip_rmse\": " << slip_rmse;
  for (const auto& r : rows)
    j << ", \"" << r.first << "\": {\"final_error_m\": " << r.second->final
      << ", \"drift_percent_of_distance\": " << pct(*r.second)
      << ", \"rmse_m\": " << r.second->rmse() << ", \"max_error_m\": " << r.second->max << "}";
  j << ", \"fixes_fused\": " << L.fused[3] << ", \"fixes_gated\": " << L.gated[3] << "}\n";
}

}  // namespace

int main(int argc, char** argv) try {
  Options o;
  if (!parse_args(argc, argv, o)) return usage();
  LoggedFixes logged;
  const std::vector<Truth> truth = read_truth(o, logged);
  const std::vector<can::CanFrame> frames = read_frames(o.candump);
  odometry::OdometryNode node(odometry::load_odometry_params(o.params));
  ScoringSink sink(truth);
  if (!o.csv_path.empty()) {
    sink.csv = std::fopen(o.csv_path.c_str(), "w");
    if (!sink.csv) throw std::runtime_error("cannot write " + o.csv_path);
    std::fprintf(
        sink.csv,
        "t_s,true_x,true_y,true_yaw,true_slip_l,true_slip_r,x,y,yaw,slip_l,"
        "slip_r,enc_x,enc_y,encgyro_x,encgyro_y,true_distance,immobilized,v,a,pitch,bax,u_l,u_r\n");
  }
  FixFeeder fixes(o, truth, logged);
  run(o, frames, fixes, node, sink);
  if (sink.csv) std::fclose(sink.csv);
  report(o, sink);
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "polibot-odometry-eval: %s\n", e.what());
  return 1;
}
