#pragma once
// Terrain model file: standardization + linear SVM one-vs-one (thesis Table 3.1), any number of
// classes (2..8). Binary little-endian, versioned, CRC-32 checksummed, at most kMaxModelBytes.
//
// Layout (version 1: moment features SiMj only; version 2: also spectral features SiFj):
//   char[4] "PBTM"; u16 version; u16 n_classes; u32 signal_table_crc; u32 signal_mask;
//   u32 window_samples; u32 hop_samples; f32 rate_hz; u16 n_features; u16 reserved;
//   [version 2 only: u32 spectral_def_crc (spectral_definition_crc() of the trainer)]
//   n_classes x { u8 name_len; char name[name_len]; i8 difficulty }
//   n_features x u8 feature index (SiMj -> (i-1)*4+(j-1), SiFj -> 80+(i-1)*8+(j-1));
//   n_features x f32 mean; n_features x f32 scale (standard deviation);
//   n_pairs x { n_features x f32 weight; f32 bias }   pairs (0,1),(0,2)..(0,K-1),(1,2)..
//   u32 crc32 of everything before it.
// Decision of pair (i,j): d = w . ((x - mean) / scale) + b; d > 0 votes for i, else for j.
// serialize() writes version 1 when no spectral feature is used (files of older builds, e.g. the
// simulator-trained default model, stay byte-identical and loadable), version 2 otherwise.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace polibot::proprio {

inline constexpr int kMaxClasses = 8;
inline constexpr int kMaxPairs = kMaxClasses * (kMaxClasses - 1) / 2;
inline constexpr size_t kMaxModelBytes = 4096;
inline constexpr int8_t kDifficultyUnknown = -1, kDifficultyLow = 0, kDifficultyMedium = 1,
                        kDifficultyHigh = 2;

// Thesis Table 4.4: sand high, gravel medium, paved ground low; other names unknown.
int8_t difficulty_for_class_name(const std::string& name);

class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// CRC of the spectral feature definition (bands, window, roll-off; spectral_features.hpp): a model
// trained against another definition is refused.
uint32_t spectral_definition_crc();

struct Model {
  static constexpr uint16_t kVersionMoments = 1, kVersionSpectral = 2;
  uint32_t signal_table_crc = 0;  // signal_table_crc() of the trainer
  uint32_t signal_mask = 0;       // signals present in the training data (bit i = S(i+1))
  uint32_t spectral_def_crc = 0;  // spectral_definition_crc() of the trainer (version 2 files)
  uint32_t window_samples = 0, hop_samples = 0;
  float rate_hz = 0;
  std::vector<std::string> class_names;
  std::vector<int8_t> difficulty;      // per class, kDifficulty*
  std::vector<uint8_t> feature_index;  // selected features
  std::vector<float> mean, scale;      // per selected feature
  std::vector<float> weights;          // n_pairs * n_features
  std::vector<float> bias;             // n_pairs

  int n_classes() const { return static_cast<int>(class_names.size()); }
  int n_features() const { return static_cast<int>(feature_index.size()); }
  int n_pairs() const { return n_classes() * (n_classes() - 1) / 2; }
  bool uses_spectral() const;
  // Size of serialize()'s output, without the 4096 B check (to report oversize sets).
  size_t byte_size() const;

  // Throws ModelError on inconsistent contents (sizes, ranges, non-finite numbers, too big).
  void validate() const;
  std::vector<uint8_t> serialize() const;
  // Throws ModelError naming `source` (bad magic/version/checksum/size/contents).
  static Model parse(const std::vector<uint8_t>& bytes, const std::string& source);
  static Model load(const std::string& path);
  void save(const std::string& path) const;
  // Throws ModelError unless the model matches this build's signal table and uses only signals
  // present in available_signals, with the given window/hop/rate.
  void check_compatible(uint32_t available_signals, int window_samples_expected,
                        int hop_samples_expected, double rate_hz_expected,
                        const std::string& source) const;
};

}  // namespace polibot::proprio
