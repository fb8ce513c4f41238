// polibot-bench-proprio: online cost of the proprioceptive terrain pipeline (one core).
//  1. sliding-window moments of 20 signals at every 100 Hz sample: streaming (WindowedMoments)
//     vs recomputing each window from scratch (two passes over the window), same data, same run,
//     for windows of 200 (default), 500 and 1000 samples; and the node's schedule (hop 100);
//  2. us per 100 Hz sample for all 20 signals (Eqs. 3.9-3.18 + streaming update + validity);
//  2c. spectral features (Eigen FFT, 8 per signal) of 20 signals at one hop, 200-sample window;
//  3. us per classification (standardization + one-vs-one linear SVM) for 3 classes x 18 features
//     (thesis best set), 4 classes x 80 and 4 x 108 features (moments + spectral of the 9 signals
//     of a Husky-like rover: about the largest model within 4 KiB) and 5 classes x 70.
// Prints a table and exits 1 if a goal is missed (>= 100x, <= 2 us/sample, <= 5 us/classification).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <vector>

#include "polibot/can/polibot_codec.hpp"
#include "polibot/core/resources.hpp"
#include "polibot/proprio/classifier.hpp"
#include "polibot/proprio/pipeline.hpp"
#include "polibot/proprio/proprio_node.hpp"
#include "polibot/proprio/spectral_features.hpp"
#include "polibot/proprio/windowed_moments.hpp"

using namespace polibot::proprio;
using Clock = std::chrono::steady_clock;

namespace {
double us_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
}

SignalInputs random_inputs(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0, 1);
  SignalInputs in;
  in.fx_n = 20 + 5 * n(rng);
  in.fz_n = 250 + 30 * n(rng);
  in.td_nm = 8 + 2 * n(rng);
  in.current_a = 5 + n(rng);
  in.pwm = 0.3 + 0.01 * n(rng);
  in.bus_v = 24 + 0.1 * n(rng);
  in.speed_rad_s[0] = 1 + 0.05 * n(rng);
  in.speed_rad_s[1] = 1 + 0.05 * n(rng);
  for (int a = 0; a < 3; ++a) {
    in.accel_m_s2[a] = (a == 2 ? 9.81 : 0) + 0.3 * n(rng);
    in.gyro_rad_s[a] = 0.05 * n(rng);
  }
  in.inputs = kAllInputs;
  return in;
}

Model random_model(int classes, int features, std::mt19937_64& rng) {
  std::normal_distribution<float> n(0, 1);
  Model m;
  m.signal_table_crc = signal_table_crc();
  m.signal_mask = (1u << kNumSignals) - 1;
  m.spectral_def_crc = spectral_definition_crc();
  m.window_samples = 200;
  m.hop_samples = 100;
  m.rate_hz = 100;
  for (int c = 0; c < classes; ++c) {
    m.class_names.push_back("class" + std::to_string(c));
    m.difficulty.push_back(kDifficultyUnknown);
  }
  for (int f = 0; f < features; ++f) {
    m.feature_index.push_back(static_cast<uint8_t>(f * kNumFeatures / features));
    m.mean.push_back(n(rng));
    m.scale.push_back(1.0f + std::fabs(n(rng)));
  }
  for (int p = 0; p < m.n_pairs(); ++p) {
    for (int f = 0; f < features; ++f) m.weights.push_back(n(rng));
    m.bias.push_back(n(rng));
  }
  return m;
}
volatile double g_sink = 0;

// The from-scratch alternative: a plain ring of samples (copy only) and a two-pass recompute.
struct ScratchWindow {
  ScratchWindow(int c, int n) : channels(c), window(n), ring(static_cast<size_t>(c) * n) {}
  void push(const double* x) {
    std::copy(x, x + channels, &ring[static_cast<size_t>(next) * channels]);
    next = (next + 1) % window;
    if (count < window) ++count;
  }
  void moments(int ch, double out[4]) const {  // the library's two-pass reference
    const int head = count < window ? 0 : next;
    two_pass_moments(ring.data() + ch, static_cast<size_t>(channels), head, count, window, out);
  }
  int channels, window;
  std::vector<double> ring;
  int next = 0, count = 0;
};

// SAMPLES argument (default 60000: 10 min at 100 Hz). Returns an exit code (0: go on) and sets
// samples.
int parse_samples(int argc, char** argv, int& samples) {
  if (argc > 2 ||
      (argc == 2 && (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0))) {
    std::printf("usage: polibot-bench-proprio [SAMPLES]  (default 60000: 10 min at 100 Hz)\n");
    return argc == 2 ? 1 : 2;
  }
  char* end = nullptr;
  const long parsed = argc > 1 ? std::strtol(argv[1], &end, 10) : 60000;  // 10 min at 100 Hz
  if (argc > 1 && (*end != '\0' || parsed < 1000 || parsed > 100000000)) {
    std::fprintf(stderr, "polibot-bench-proprio: SAMPLES must be a whole number 1000..1e8\n");
    return 2;
  }
  samples = static_cast<int>(parsed);
  return 0;
}

// 1. streaming vs from scratch: moments of the window ending at every sample (hop 1), for the
//    default 2 s window and longer ones (the ratio grows with N: O(1) vs O(N) per sample).
//    Returns the speed-up at the default window.
double bench_sliding_moments(const std::vector<double>& data, int samples) {
  double out[4];
  std::printf("sliding-window moments of 20 signals, a window ending at every 100 Hz sample:\n");
  std::printf("  %8s %14s %14s %9s\n", "window", "streaming", "from scratch", "speed-up");
  double speedup_default = 0;
  for (int window : {200, 500, 1000}) {
    WindowedMoments stream(kNumSignals, window);
    ScratchWindow scratch(kNumSignals, window);
    auto t0 = Clock::now();
    for (int i = 0; i < samples; ++i) {
      stream.push(&data[static_cast<size_t>(i) * kNumSignals]);
      for (int s = 0; s < kNumSignals; ++s) {
        stream.moments(s, out);
        g_sink = g_sink + out[3];
      }
    }
    const double per_stream = us_since(t0) / samples;
    const int scratch_samples = samples / 10;  // slow path: a tenth of the samples is enough
    t0 = Clock::now();
    for (int i = 0; i < scratch_samples; ++i) {
      scratch.push(&data[static_cast<size_t>(i) * kNumSignals]);
      for (int s = 0; s < kNumSignals; ++s) {
        scratch.moments(s, out);
        g_sink = g_sink + out[3];
      }
    }
    const double per_scratch = us_since(t0) / scratch_samples;
    std::printf("  %8d %11.3f us %11.3f us %8.1fx%s\n", window, per_stream, per_scratch,
                per_scratch / per_stream,
                window == 200 ? "   <- default 2 s window (goal >= 100x)" : "");
    if (window == 200) speedup_default = per_scratch / per_stream;
  }
  return speedup_default;
}

// 1b. the node's actual schedule: one window published every hop (100 samples) of a 200-sample
//     window. Streaming: 100 O(1) updates + one extraction; scratch: store 100 samples + one
//     two-pass recompute.
void bench_hop_moments(const std::vector<double>& data, int samples) {
  double out[4];
  WindowedMoments stream(kNumSignals, 200);
  ScratchWindow scratch(kNumSignals, 200);
  const int hop = 100, windows = samples / hop;
  auto t0 = Clock::now();
  for (int i = 0; i < windows * hop; ++i) {
    stream.push(&data[static_cast<size_t>(i) * kNumSignals]);
    if ((i + 1) % hop == 0)
      for (int s = 0; s < kNumSignals; ++s) {
        stream.moments(s, out);
        g_sink = g_sink + out[3];
      }
  }
  const double per_stream = us_since(t0) / windows;
  t0 = Clock::now();
  for (int i = 0; i < windows * hop; ++i) {
    scratch.push(&data[static_cast<size_t>(i) * kNumSignals]);
    if ((i + 1) % hop == 0)
      for (int s = 0; s < kNumSignals; ++s) {
        scratch.moments(s, out);
        g_sink = g_sink + out[3];
      }
  }
  const double per_scratch = us_since(t0) / windows;
  std::printf(
      "per published window at hop 100 / window 200 (incl. the 100 sample updates): streaming "
      "%.3f us, from scratch %.3f us (%.1fx)\n",
      per_stream, per_scratch, per_scratch / per_stream);
}

// 2. full per-sample path of the node's pipeline with a moments-only model (like the shipped
//    simulator model: all 80 moments): signals + streaming moments + flags + SVM every hop.
//    2d: the same without a model (dataset mode): the spectral features of all 20 signals are
//    then computed at every hop too. Returns us per sample with the model.
double bench_pipeline(int samples, std::mt19937_64& rng) {
  std::vector<SignalInputs> ins(4096);
  for (auto& in : ins) in = random_inputs(rng);
  WindowReport rep;
  double per_sample = 0;
  for (bool spectral : {false, true}) {
    Model mm = random_model(3, 80, rng);
    for (int f = 0; f < 80; ++f) mm.feature_index[f] = static_cast<uint8_t>(f);  // moments only
    PipelineConfig pc;
    TerrainPipeline pipe(pc, spectral ? nullptr : &mm);
    auto t0 = Clock::now();
    for (int i = 0; i < samples; ++i) {
      if (pipe.push(ins[i & 4095], kAllInputs, i * 10000LL, rep)) g_sink = g_sink + rep.features[5];
    }
    const double per = us_since(t0) / samples;
    if (!spectral) {
      per_sample = per;
      std::printf(
          "per 100 Hz sample, 20 signals + moments update (+ 80-moment SVM every hop): "
          "%.3f us  (goal <= 2 us)\n",
          per);
    } else {
      std::printf(
          "per 100 Hz sample, 20 signals + moments + spectral features of all 20 signals "
          "every hop (dataset mode): %.3f us\n",
          per);
    }
  }
  return per_sample;
}

// 2c. spectral features at one hop: 20 signals x (copy window + Hann + FFT + bands).
void bench_spectral(const std::vector<double>& data, int samples) {
  SpectralFeatures sf(200);
  double f[kNumSpectral];
  const int hops = 2000;
  const auto t1 = Clock::now();
  for (int h = 0; h < hops; ++h)
    for (int s = 0; s < kNumSignals; ++s) {
      sf.compute(&data[static_cast<size_t>((h * 7 + s) % (samples - 200))], f);
      g_sink = g_sink + f[5];
    }
  std::printf(
      "spectral features of 20 signals at one hop (200-sample window, Eigen FFT): %.2f us\n",
      us_since(t1) / hops);
}

// The CAN frames of `ticks` 100 Hz ticks: status 1/2 of both motors, IMU, load cell.
std::vector<polibot::can::CanFrame> node_frames(int ticks, std::mt19937_64& rng) {
  polibot::can::Encoder enc;
  std::vector<polibot::can::CanFrame> frames;
  std::normal_distribution<double> n(0, 1);
  for (int t = 0; t < ticks; ++t) {
    polibot::can::CanFrame f;
    const int64_t ts = t * 10000LL;
    auto add = [&](bool ok) {
      if (!ok) return;
      f.timestamp_us = ts;
      frames.push_back(f);
    };
    for (int s = 0; s < 2; ++s) {
      const auto side = s ? polibot::can::Side::Right : polibot::can::Side::Left;
      add(enc.encode(polibot::can::MotorStatus1{side, t, 30 + n(rng)}, f));
      add(enc.encode(polibot::can::MotorStatus2{side, 5 + 0.1 * n(rng), 0.3, 24}, f));
    }
    add(enc.encode(polibot::can::ImuAccel{{0.1 * n(rng), 0.1 * n(rng), 9.81 + 0.3 * n(rng)}}, f));
    add(enc.encode(polibot::can::ImuGyro{{0.01 * n(rng), 0.01 * n(rng), 0.01 * n(rng)}}, f));
    add(enc.encode(polibot::can::LoadCell{20 + n(rng), 240 + 5 * n(rng), 8 + 0.3 * n(rng)}, f));
  }
  return frames;
}

// 2b. the whole node per 100 Hz tick: decode the tick's 9 CAN frames (codec), sample, signals,
//     moments, a classification every hop, POLIBOT_SENSORS every 5th tick (into a null sink).
void bench_node(std::mt19937_64& rng) {
  ProprioConfig cfg = load_proprio_params(polibot::core::find_config("proprio.yaml"));
  Model m = random_model(3, 18, rng);
  ProprioNode node(cfg, m);
  struct NullSink final : polibot::core::MessageSink {
    void publish_raw(const char*, const uint8_t*, int, int64_t) override {}
  } lcm_sink;
  struct NullCan final : polibot::core::CanSink {
    bool send(const polibot::can::CanFrame&) override { return true; }
  } can_sink;
  polibot::core::NodeOutputs out{lcm_sink, can_sink};
  const int ticks = 20000;
  const std::vector<polibot::can::CanFrame> frames = node_frames(ticks, rng);
  size_t i = 0;
  const auto t0 = Clock::now();
  for (int t = 0; t < ticks; ++t) {
    const int64_t ts = t * 10000LL;
    while (i < frames.size() && frames[i].timestamp_us <= ts) node.on_can(frames[i++]);
    node.step(ts, out);
  }
  const double per_tick = us_since(t0) / ticks;
  std::printf(
      "whole node per 100 Hz tick (decode %zu frames/tick + sample + 20 signals + moments + "
      "per-hop SVM + publish): %.3f us\n",
      frames.size() / ticks, per_tick);
}

// 3. classification. Returns false when a shape misses the goal.
bool bench_classification(std::mt19937_64& rng) {
  bool ok = true;
  const int shapes[4][2] = {{3, 18}, {4, 80}, {4, 108}, {5, 70}};
  for (const auto& sh : shapes) {
    Model m = random_model(sh[0], sh[1], rng);
    Classifier clf(m, 1e300);
    std::vector<double> feats(kNumFeatures);
    Classification res;
    const int reps = 200000;
    const auto t0 = Clock::now();
    for (int r = 0; r < reps; ++r) {
      feats[r % kNumFeatures] = static_cast<double>(r & 7);
      clf.classify(feats.data(), res);
      g_sink = g_sink + res.confidence;
    }
    const double per = us_since(t0) / reps;
    std::printf("classification %d classes x %2d features (%zu B model): %.3f us  (goal <= 5 us)\n",
                sh[0], sh[1], m.serialize().size(), per);
    ok = ok && per <= 5.0;
  }
  return ok;
}
}  // namespace

int main(int argc, char** argv) {
  int samples = 0;
  if (const int rc = parse_samples(argc, argv, samples)) return rc == 1 ? 0 : rc;
  std::mt19937_64 rng(42);
  std::vector<double> data(static_cast<size_t>(samples) * kNumSignals);
  const VehicleConstants k;
  for (int i = 0; i < samples; ++i) {
    SignalInputs in = random_inputs(rng);
    compute_signals(in, k, &data[static_cast<size_t>(i) * kNumSignals]);
  }
  bool ok = bench_sliding_moments(data, samples) >= 100;
  bench_hop_moments(data, samples);
  ok = bench_pipeline(samples, rng) <= 2.0 && ok;
  bench_spectral(data, samples);
  bench_node(rng);
  ok = bench_classification(rng) && ok;
  std::printf("%s\n", ok ? "ALL GOALS MET" : "GOAL MISSED");
  return ok ? 0 : 1;
}
