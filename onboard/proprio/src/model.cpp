#include "polibot/proprio/model.hpp"

#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>

#include "polibot/proprio/crc32.hpp"
#include "polibot/proprio/signals.hpp"

namespace polibot::proprio {
namespace {

class Writer {
 public:
  template <class T>
  void put(T v) {
    uint8_t b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));  // x86/ARM little-endian hosts only (static_assert below)
    bytes.insert(bytes.end(), b, b + sizeof(T));
  }
  std::vector<uint8_t> bytes;
};

class Reader {
 public:
  Reader(const std::vector<uint8_t>& b, size_t end, const std::string& src)
      : b_(b), end_(end), src_(src) {}
  template <class T>
  T get() {
    if (pos_ + sizeof(T) > end_) throw ModelError(src_ + ": model file truncated");
    T v;
    std::memcpy(&v, b_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  size_t pos() const { return pos_; }

 private:
  const std::vector<uint8_t>& b_;
  size_t end_;
  const std::string& src_;
  size_t pos_ = 0;
};

static_assert(sizeof(float) == 4, "IEEE float expected");
constexpr char kMagic[4] = {'P', 'B', 'T', 'M'};

}  // namespace

uint32_t spectral_definition_crc() {
  // Bump the text when spectral_features.cpp changes what a feature means.
  static const char kDef[] =
      "SiF1..5 log10(1e-12+band power), Hann periodic, bands 0,1/16,1/8,1/4,1/2,1 of Nyquist; "
      "F6 centroid/fN; F7 rolloff 0.85/fN; F8 zero-crossing rate; demeaned; v1";
  return Crc32::of(kDef, sizeof kDef);
}

bool Model::uses_spectral() const {
  for (uint8_t f : feature_index)
    if (is_spectral_feature(f)) return true;
  return false;
}

size_t Model::byte_size() const {
  size_t n = 4 + 2 + 2 + 4 + 4 + 4 + 4 + 4 + 2 + 2 + (uses_spectral() ? 4 : 0);
  for (const auto& c : class_names) n += 1 + c.size() + 1;
  n += feature_index.size() * (1 + 4 + 4);
  n += static_cast<size_t>(n_pairs()) * (feature_index.size() + 1) * 4;
  return n + 4;
}

int8_t difficulty_for_class_name(const std::string& name) {
  std::string n;
  for (char c : name) n += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (n == "sand") return kDifficultyHigh;
  if (n == "gravel") return kDifficultyMedium;
  if (n == "paved" || n == "paved_ground" || n == "paved ground") return kDifficultyLow;
  return kDifficultyUnknown;
}

void Model::validate() const {
  const int k = n_classes(), f = n_features();
  if (k < 2 || k > kMaxClasses)
    throw ModelError("model: n_classes must be 2.." + std::to_string(kMaxClasses));
  if (static_cast<int>(difficulty.size()) != k) throw ModelError("model: difficulty size");
  if (f < 1 || f > kNumFeatures)
    throw ModelError("model: n_features must be 1.." + std::to_string(kNumFeatures));
  if (static_cast<int>(mean.size()) != f || static_cast<int>(scale.size()) != f)
    throw ModelError("model: mean/scale size");
  if (static_cast<int>(weights.size()) != n_pairs() * f ||
      static_cast<int>(bias.size()) != n_pairs())
    throw ModelError("model: weights/bias size");
  for (int i = 0; i < f; ++i) {
    if (feature_index[i] >= kNumFeatures) throw ModelError("model: feature index out of range");
    if (!(signal_mask & (1u << feature_signal(feature_index[i]))))
      throw ModelError("model: feature uses a signal absent from its signal list");
    if (!std::isfinite(mean[i]) || !std::isfinite(scale[i]) || !(scale[i] > 0))
      throw ModelError("model: mean/scale must be finite, scale > 0");
  }
  for (float w : weights)
    if (!std::isfinite(w)) throw ModelError("model: non-finite weight");
  for (float b : bias)
    if (!std::isfinite(b)) throw ModelError("model: non-finite bias");
  for (int8_t d : difficulty)
    if (d < kDifficultyUnknown || d > kDifficultyHigh) throw ModelError("model: bad difficulty");
  for (const auto& n : class_names)
    if (n.empty() || n.size() > 32) throw ModelError("model: class name must be 1..32 chars");
  if (window_samples < 2 || hop_samples < 1 || !(rate_hz > 0))
    throw ModelError("model: bad window/hop/rate");
}

std::vector<uint8_t> Model::serialize() const {
  validate();
  Writer w;
  for (char c : kMagic) w.put<char>(c);
  const bool spectral = uses_spectral();
  w.put<uint16_t>(spectral ? kVersionSpectral : kVersionMoments);
  w.put<uint16_t>(static_cast<uint16_t>(n_classes()));
  w.put<uint32_t>(signal_table_crc);
  w.put<uint32_t>(signal_mask);
  w.put<uint32_t>(window_samples);
  w.put<uint32_t>(hop_samples);
  w.put<float>(rate_hz);
  w.put<uint16_t>(static_cast<uint16_t>(n_features()));
  w.put<uint16_t>(0);
  if (spectral) w.put<uint32_t>(spectral_def_crc);
  for (int k = 0; k < n_classes(); ++k) {
    w.put<uint8_t>(static_cast<uint8_t>(class_names[k].size()));
    for (char c : class_names[k]) w.put<char>(c);
    w.put<int8_t>(difficulty[k]);
  }
  for (uint8_t f : feature_index) w.put<uint8_t>(f);
  for (float v : mean) w.put<float>(v);
  for (float v : scale) w.put<float>(v);
  for (int p = 0; p < n_pairs(); ++p) {
    for (int f = 0; f < n_features(); ++f) w.put<float>(weights[p * n_features() + f]);
    w.put<float>(bias[p]);
  }
  w.put<uint32_t>(Crc32::of(w.bytes.data(), w.bytes.size()));
  if (w.bytes.size() > kMaxModelBytes)
    throw ModelError("model: serialized size " + std::to_string(w.bytes.size()) +
                     " B exceeds the 4096 B limit (fewer features or classes)");
  return w.bytes;
}

Model Model::parse(const std::vector<uint8_t>& bytes, const std::string& src) {
  if (bytes.size() > kMaxModelBytes)
    throw ModelError(src + ": model file is " + std::to_string(bytes.size()) + " B, limit 4096 B");
  if (bytes.size() < 8 || std::memcmp(bytes.data(), kMagic, 4) != 0)
    throw ModelError(src + ": not a Polibot terrain model (magic PBTM missing)");
  uint32_t stored = 0;
  std::memcpy(&stored, bytes.data() + bytes.size() - 4, 4);
  if (Crc32::of(bytes.data(), bytes.size() - 4) != stored)
    throw ModelError(src + ": model checksum mismatch (file corrupted)");
  Reader r(bytes, bytes.size() - 4, src);
  for (int i = 0; i < 4; ++i) r.get<char>();
  const uint16_t version = r.get<uint16_t>();
  if (version != kVersionMoments && version != kVersionSpectral)
    throw ModelError(src + ": model version " + std::to_string(version) + ", this build reads " +
                     std::to_string(kVersionMoments) + " and " + std::to_string(kVersionSpectral));
  Model m;
  const int k = r.get<uint16_t>();
  if (k < 2 || k > kMaxClasses) throw ModelError(src + ": bad class count");
  m.signal_table_crc = r.get<uint32_t>();
  m.signal_mask = r.get<uint32_t>();
  m.window_samples = r.get<uint32_t>();
  m.hop_samples = r.get<uint32_t>();
  m.rate_hz = r.get<float>();
  const int f = r.get<uint16_t>();
  r.get<uint16_t>();
  if (version == kVersionSpectral) m.spectral_def_crc = r.get<uint32_t>();
  if (f < 1 || f > kNumFeatures) throw ModelError(src + ": bad feature count");
  for (int c = 0; c < k; ++c) {
    const int len = r.get<uint8_t>();
    std::string name;
    for (int i = 0; i < len; ++i) name += r.get<char>();
    m.class_names.push_back(name);
    m.difficulty.push_back(r.get<int8_t>());
  }
  for (int i = 0; i < f; ++i) m.feature_index.push_back(r.get<uint8_t>());
  for (int i = 0; i < f; ++i) m.mean.push_back(r.get<float>());
  for (int i = 0; i < f; ++i) m.scale.push_back(r.get<float>());
  for (int p = 0; p < m.n_pairs(); ++p) {
    for (int i = 0; i < f; ++i) m.weights.push_back(r.get<float>());
    m.bias.push_back(r.get<float>());
  }
  if (r.pos() != bytes.size() - 4) throw ModelError(src + ": trailing bytes in model file");
  if (m.uses_spectral() != (version == kVersionSpectral))
    throw ModelError(
        src + ": version " + std::to_string(version) +
        (m.uses_spectral() ? " file uses spectral features" : " file without spectral features"));
  try {
    m.validate();
  } catch (const ModelError& e) {
    throw ModelError(src + ": " + e.what());
  }
  return m;
}

Model Model::load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ModelError(path + ": cannot open model file");
  std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                             std::istreambuf_iterator<char>());
  return parse(bytes, path);
}

void Model::save(const std::string& path) const {
  const std::vector<uint8_t> bytes = serialize();
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw ModelError(path + ": cannot write model file");
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
  if (!out) throw ModelError(path + ": write failed");
}

void Model::check_compatible(uint32_t available_signals, int window_expected, int hop_expected,
                             double rate_expected, const std::string& src) const {
  if (signal_table_crc != proprio::signal_table_crc())
    throw ModelError(src + ": model was trained on a different signal list (signal table CRC " +
                     std::to_string(signal_table_crc) + ", this build " +
                     std::to_string(proprio::signal_table_crc()) + "): retrain it");
  if (uses_spectral() && spectral_def_crc != spectral_definition_crc())
    throw ModelError(src + ": model was trained on a different spectral feature definition (CRC " +
                     std::to_string(spectral_def_crc) + ", this build " +
                     std::to_string(spectral_definition_crc()) + "): retrain it");
  for (uint8_t fi : feature_index) {
    const int s = feature_signal(fi);
    if (!(available_signals & (1u << s))) {
      char name[8];
      feature_name(fi, name);
      throw ModelError(src + ": model feature " + name + " needs signal " + signal_info(s).id +
                       " (" + signal_info(s).symbol + "), which this process does not provide");
    }
  }
  if (static_cast<int>(window_samples) != window_expected ||
      static_cast<int>(hop_samples) != hop_expected ||
      std::fabs(rate_hz - rate_expected) > 1e-3 * rate_expected)
    throw ModelError(src + ": model window " + std::to_string(window_samples) + " samples / hop " +
                     std::to_string(hop_samples) + " at " + std::to_string(rate_hz) +
                     " Hz does not match the configured window " + std::to_string(window_expected) +
                     " / hop " + std::to_string(hop_expected) + " at " +
                     std::to_string(rate_expected) + " Hz");
}

}  // namespace polibot::proprio
