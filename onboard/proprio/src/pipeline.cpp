#include "polibot/proprio/pipeline.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>

namespace polibot::proprio {

void describe_inputs(uint32_t inputs, char* out, int size) {
  static const char* const kNames[8] = {
      "load cell",        "left motor current", "left PWM",  "left bus voltage",
      "left motor speed", "right motor speed",  "IMU accel", "IMU gyro"};
  int pos = 0;
  out[0] = 0;
  for (int b = 0; b < 8 && pos < size - 1; ++b) {
    if (!(inputs & (1u << b))) continue;
    const int n = std::snprintf(out + pos, size - pos, "%s%s", pos ? ", " : "", kNames[b]);
    if (n < 0) break;
    pos += n;
  }
}

TerrainPipeline::TerrainPipeline(const PipelineConfig& config, const Model* model)
    : config_(config),
      moments_(kNumSignals, config.window_samples),
      spectral_(config.window_samples) {
  if (config.hop_samples < 1) throw ModelError("pipeline: hop_samples must be >= 1");
  window_buf_.assign(config.window_samples, 0.0);
  flag_ring_.assign(config.window_samples, 0);
  time_ring_.assign(config.window_samples, 0);
  required_inputs_ = config.required_inputs & kAllInputs;
  if (model) {
    model->check_compatible(signals_from_inputs(kAllInputs), config.window_samples,
                            config.hop_samples, config.rate_hz, "model");
    classifier_ = std::make_unique<Classifier>(*model, config.max_abs_z);
    uint32_t sig = 0;
    spectral_signals_ = 0;
    for (uint8_t f : model->feature_index) {
      sig |= 1u << feature_signal(f);
      if (is_spectral_feature(f)) spectral_signals_ |= 1u << feature_signal(f);
    }
    required_inputs_ = inputs_for_signals(sig);
  }
}

void TerrainPipeline::reset() {
  moments_.reset();
  ring_head_ = ring_count_ = 0;
  for (int& c : bit_counts_) c = 0;
  samples_total_ = 0;
}

bool TerrainPipeline::push(const SignalInputs& in, uint32_t ever_seen, int64_t t_us,
                           WindowReport& out) {
  ring_push(sample_flags(in, ever_seen), t_us);
  if (samples_total_ % config_.hop_samples != 0) return false;
  // ---- one hop: report the window ----
  window_features(t_us, out);
  data_validity(out);
  classify(out);
  return true;
}

// The sample's signals (held for stale inputs) and its flag bits: absent inputs, missing, stale,
// out of range, not moving.
uint16_t TerrainPipeline::sample_flags(const SignalInputs& in, uint32_t ever_seen) {
  // A stale input (seen before, no fresh frame now) keeps its last value: its signals are computed
  // from the held value, and the sample is counted as stale. Never-seen inputs give no signal.
  SignalInputs held = in;
  held.inputs = (in.inputs | ever_seen) & kAllInputs;
  const uint32_t sflags = compute_signals(held, config_.vehicle, last_signals_);
  const uint32_t absent = ~held.inputs & kAllInputs;
  const uint32_t missing = required_inputs_ & ~ever_seen & kAllInputs;
  const uint32_t stale = required_inputs_ & ever_seen & ~in.inputs & kAllInputs;
  if (missing) missing_inputs_seen_ = missing;
  if (stale) stale_inputs_seen_ = stale;
  uint16_t f = static_cast<uint16_t>(absent);
  if (missing) f |= 1u << kBitMissing;
  if (stale) f |= 1u << kBitStale;
  if (sflags & kFlagOutOfRange) f |= 1u << kBitOutOfRange;
  if (sflags & kFlagNotMoving) f |= 1u << kBitNotMoving;
  return f;
}

// Appends the sample (flags, time, signals) to the window ring, retiring the oldest when full.
void TerrainPipeline::ring_push(uint16_t f, int64_t t_us) {
  const int n = config_.window_samples;
  int slot;
  if (ring_count_ == n) {
    slot = ring_head_;
    const uint16_t old = flag_ring_[slot];
    for (int b = 0; b < kNumBits; ++b)
      if (old & (1u << b)) --bit_counts_[b];
    ring_head_ = (ring_head_ + 1) % n;
  } else {
    slot = (ring_head_ + ring_count_) % n;
    ++ring_count_;
  }
  flag_ring_[slot] = f;
  time_ring_[slot] = t_us;
  for (int b = 0; b < kNumBits; ++b)
    if (f & (1u << b)) ++bit_counts_[b];
  moments_.push(last_signals_);
  ++samples_total_;
}

// Window span, signal mask and feature vector (moments; spectra of a full window).
void TerrainPipeline::window_features(int64_t t_us, WindowReport& out) {
  out.n_samples = ring_count_;
  out.start_us = time_ring_[ring_head_];
  out.end_us = t_us;
  uint32_t present_inputs = 0;
  for (int b = 0; b < 8; ++b)
    if (bit_counts_[b] == 0) present_inputs |= 1u << b;
  out.signal_mask = signals_from_inputs(present_inputs);
  const bool full = ring_count_ == config_.window_samples;
  for (int s = 0; s < kNumSignals; ++s) {
    double* m = &out.features[s * kNumMoments];
    double* sp = &out.features[kNumMomentFeatures + s * kNumSpectral];
    const bool present = (out.signal_mask & (1u << s)) && ring_count_ > 0;
    if (present) {
      moments_.moments(s, m);
    } else {
      m[0] = m[1] = m[2] = m[3] = 0.0;
    }
    if (present && full && (spectral_signals_ & (1u << s))) {
      moments_.copy_window(s, window_buf_.data());
      spectral_.compute(window_buf_.data(), sp);
    } else {
      for (int j = 0; j < kNumSpectral; ++j) sp[j] = 0.0;
    }
  }
  out.stale_samples = bit_counts_[kBitStale];
}

void TerrainPipeline::data_validity(WindowReport& out) const {
  // Data validity, independent of the model (datasets keep only kOk windows).
  char names[128];
  out.data_reason = Reason::kOk;
  std::snprintf(out.data_detail, sizeof out.data_detail, "ok");
  if (ring_count_ < config_.window_samples) {
    out.data_reason = Reason::kWarmup;
    std::snprintf(out.data_detail, sizeof out.data_detail, "warm-up: %d of %d samples", ring_count_,
                  config_.window_samples);
  } else if (bit_counts_[kBitMissing]) {
    out.data_reason = Reason::kMissingSensor;
    describe_inputs(missing_inputs_seen_, names, sizeof names);
    std::snprintf(out.data_detail, sizeof out.data_detail, "missing: %.80s", names);
  } else if (bit_counts_[kBitStale] > config_.max_stale_samples) {
    out.data_reason = Reason::kStaleSensor;
    describe_inputs(stale_inputs_seen_, names, sizeof names);
    std::snprintf(out.data_detail, sizeof out.data_detail, "stale in %d samples (limit %d): %.50s",
                  bit_counts_[kBitStale], config_.max_stale_samples, names);
  } else if (bit_counts_[kBitOutOfRange]) {
    out.data_reason = Reason::kOutOfRange;
    std::snprintf(out.data_detail, sizeof out.data_detail,
                  "%d samples out of range (non-finite input or F_z below limit)",
                  bit_counts_[kBitOutOfRange]);
  } else if (bit_counts_[kBitNotMoving]) {
    out.data_reason = Reason::kNotMoving;
    std::snprintf(out.data_detail, sizeof out.data_detail, "not moving in %d samples",
                  bit_counts_[kBitNotMoving]);
  }
}

// The model's decision, overridden (votes and decisions kept) when the data is not valid.
void TerrainPipeline::classify(WindowReport& out) const {
  Classification& r = out.result;
  r.class_id = kClassUnknown;
  r.difficulty = kDifficultyUnknown;
  r.confidence = 0;
  if (!classifier_) {
    r.reason = Reason::kNoModel;
    std::snprintf(r.reason_detail, sizeof r.reason_detail, "no model loaded");
    r.n_classes = r.n_pairs = r.n_features = 0;
    return;
  }
  classifier_->classify(out.features, r);  // fills votes/decisions/features even if overridden
  if (out.data_reason != Reason::kOk) {
    r.class_id = kClassUnknown;
    r.difficulty = kDifficultyUnknown;
    r.confidence = 0;
    r.reason = out.data_reason;
    std::snprintf(r.reason_detail, sizeof r.reason_detail, "%s", out.data_detail);
  }
  // else: the classifier's own result (OK, or OUT_OF_RANGE for features far outside training)
}

}  // namespace polibot::proprio
