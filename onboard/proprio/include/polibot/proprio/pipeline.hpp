#pragma once
// Sample -> 20 signals -> streaming windowed moments -> per-hop window report with classification.
// Used identically by the onboard node (live CAN) and by polibot-terrain (logs, CSV datasets), so
// both produce the same features and classes for the same samples.
//
// A window is classified only if its samples are valid for the model: every input the model needs
// received (else MISSING_SENSOR), at most max_stale_samples samples with a stale input (seen
// before but no fresh frame: last value held; else STALE_SENSOR), no out-of-range input
// (OUT_OF_RANGE), rover moving in every sample (NOT_MOVING); otherwise the class is UNKNOWN.
// Reports come every hop_samples samples; before the window is full they say WARMUP.
// Features: the 4 streaming moments of every signal (O(1) per sample) and, at each hop of a full
// window, the spectral features (spectral_features.hpp) of the signals that need them: all present
// signals without a model (datasets), only those the model uses otherwise.
#include <cstdint>
#include <memory>
#include <vector>

#include "polibot/proprio/classifier.hpp"
#include "polibot/proprio/signals.hpp"
#include "polibot/proprio/spectral_features.hpp"
#include "polibot/proprio/windowed_moments.hpp"

namespace polibot::proprio {

struct PipelineConfig {
  int window_samples = 200;  // 2 s at 100 Hz (thesis ws = 2 s)
  int hop_samples = 100;
  double rate_hz = 100;
  VehicleConstants vehicle;
  double max_abs_z = 10;  // see Classifier
  // Stale samples (an input without a fresh frame, last value held) tolerated per window; more
  // make the window STALE_SENSOR. 0 = strict.
  int max_stale_samples = 0;
  // Inputs a window needs when there is no model (datasets: the inputs the dataset has).
  uint32_t required_inputs = kAllInputs;
};

struct WindowReport {
  int64_t start_us = 0, end_us = 0;  // times of the oldest / newest sample in the window
  int n_samples = 0;
  uint32_t signal_mask = 0;          // signals whose inputs were fresh in every sample
  int stale_samples = 0;             // samples with a stale (held) input the model needs
  Reason data_reason = Reason::kOk;  // window validity regardless of the model
  char data_detail[96] = "ok";
  double features[kNumFeatures] = {};  // all SiMj, SiFj (0 for signals not in signal_mask)
  Classification result;
};

class TerrainPipeline {
 public:
  // model may be null: windows are then reported with reason NO_MODEL. Throws ModelError if the
  // model does not match the configuration (window, hop, rate, signal table).
  TerrainPipeline(const PipelineConfig& config, const Model* model);
  // One sample at time t_us. ever_seen: inputs received at least once (to tell missing from
  // stale). Returns true when a hop completed and `out` was filled. No allocation.
  bool push(const SignalInputs& in, uint32_t ever_seen, int64_t t_us, WindowReport& out);
  void reset();
  // Inputs the model needs (kAllInputs without a model).
  uint32_t required_inputs() const { return required_inputs_; }
  const PipelineConfig& config() const { return config_; }
  bool has_model() const { return classifier_ != nullptr; }
  const Classifier* classifier() const { return classifier_.get(); }
  // Last computed signal values (for diagnostics).
  const double* last_signals() const { return last_signals_; }

 private:
  uint16_t sample_flags(const SignalInputs& in, uint32_t ever_seen);
  void ring_push(uint16_t flags, int64_t t_us);
  void window_features(int64_t t_us, WindowReport& out);
  void data_validity(WindowReport& out) const;
  void classify(WindowReport& out) const;
  // Per-sample flag bits, counted over the window.
  enum : int { kBitMissing = 8, kBitStale, kBitOutOfRange, kBitNotMoving, kNumBits };
  PipelineConfig config_;
  std::unique_ptr<Classifier> classifier_;
  uint32_t required_inputs_ = kAllInputs;
  WindowedMoments moments_;
  SpectralFeatures spectral_;
  uint32_t spectral_signals_ = (1u << kNumSignals) - 1;  // signals whose SiFj are computed
  std::vector<double> window_buf_;                       // one channel of the window, oldest first
  std::vector<uint16_t> flag_ring_;
  std::vector<int64_t> time_ring_;
  int ring_head_ = 0, ring_count_ = 0;
  int bit_counts_[kNumBits] = {};
  uint32_t missing_inputs_seen_ = 0, stale_inputs_seen_ = 0;  // most recent offenders
  int64_t samples_total_ = 0;
  double last_signals_[kNumSignals] = {};
};

// Human-readable list of input names in a mask, e.g. "load cell, IMU gyro" (no allocation).
void describe_inputs(uint32_t inputs, char* out, int size);

}  // namespace polibot::proprio
