#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>

#include "polibot/proprio/classifier.hpp"
#include "polibot/proprio/crc32.hpp"
#include "polibot/proprio/model.hpp"
#include "test_util.hpp"

using namespace polibot::proprio;
using polibot::proprio::testing::one_feature_model;

namespace {
std::string what_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Model, SerializeParseRoundTrip) {
  Model m = one_feature_model(7, {"paved", "gravel", "sand"}, 0.5f, 2.0f);
  const std::vector<uint8_t> bytes = m.serialize();
  EXPECT_LE(bytes.size(), kMaxModelBytes);
  const Model p = Model::parse(bytes, "mem");
  EXPECT_EQ(p.class_names, m.class_names);
  EXPECT_EQ(p.difficulty,
            (std::vector<int8_t>{kDifficultyLow, kDifficultyMedium, kDifficultyHigh}));
  EXPECT_EQ(p.feature_index, m.feature_index);
  EXPECT_EQ(p.weights, m.weights);
  EXPECT_EQ(p.bias, m.bias);
  EXPECT_EQ(p.serialize(), bytes);
}

TEST(Model, FileRoundTrip) {
  const std::string path = std::string(POLIBOT_BINARY_DIR) + "/test_model_roundtrip.pbtm";
  Model m = one_feature_model(3, {"a", "b"}, 0.f, 1.f);
  m.save(path);
  EXPECT_EQ(Model::load(path).serialize(), m.serialize());
  std::filesystem::remove(path);
}

TEST(Model, CorruptedByteIsRefusedByChecksum) {
  std::vector<uint8_t> bytes = one_feature_model(3, {"a", "b"}, 0.f, 1.f).serialize();
  bytes[bytes.size() / 2] ^= 0x10;
  EXPECT_NE(what_of([&] { Model::parse(bytes, "m.pbtm"); }).find("checksum"), std::string::npos);
}

TEST(Model, OtherVersionIsRefused) {
  std::vector<uint8_t> bytes = one_feature_model(3, {"a", "b"}, 0.f, 1.f).serialize();
  bytes[4] = 9;  // version low byte
  // fix up the checksum so only the version is wrong
  const uint32_t crc = Crc32::of(bytes.data(), bytes.size() - 4);
  std::memcpy(bytes.data() + bytes.size() - 4, &crc, 4);
  EXPECT_NE(what_of([&] { Model::parse(bytes, "m.pbtm"); }).find("version 9"), std::string::npos);
}

TEST(Model, NotAModelFileIsRefused) {
  const std::vector<uint8_t> bytes = {'h', 'e', 'l', 'l', 'o', '!', '!', '!'};
  EXPECT_NE(what_of([&] { Model::parse(bytes, "x"); }).find("magic"), std::string::npos);
}

TEST(Model, DifferentSignalListIsRefusedWithAClearError) {
  Model m = one_feature_model(3, {"a", "b"}, 0.f, 1.f);
  m.signal_table_crc ^= 1;
  const std::string err = what_of([&] { m.check_compatible(0xFFFFFu, 200, 100, 100, "m.pbtm"); });
  EXPECT_NE(err.find("different signal list"), std::string::npos) << err;
}

TEST(Model, FeatureOfAMissingSignalIsRefused) {
  Model m = one_feature_model(kFz * 4 + 1, {"a", "b"}, 0.f, 1.f);  // S2M2
  const std::string err =
      what_of([&] { m.check_compatible(0xFFFFFu & ~(1u << kFz), 200, 100, 100, "m.pbtm"); });
  EXPECT_NE(err.find("S2M2"), std::string::npos) << err;
}

TEST(Model, WindowMismatchIsRefused) {
  Model m = one_feature_model(3, {"a", "b"}, 0.f, 1.f);
  EXPECT_THROW(m.check_compatible(0xFFFFFu, 100, 100, 100, "m"), ModelError);
  EXPECT_NO_THROW(m.check_compatible(0xFFFFFu, 200, 100, 100, "m"));
}

TEST(Model, TooLargeModelIsRefused) {
  Model m;
  m.signal_table_crc = signal_table_crc();
  m.signal_mask = 0xFFFFFu;
  m.window_samples = 200;
  m.hop_samples = 100;
  m.rate_hz = 100;
  for (int c = 0; c < 8; ++c) {
    m.class_names.push_back("c" + std::to_string(c));
    m.difficulty.push_back(kDifficultyUnknown);
  }
  for (int f = 0; f < 80; ++f) {
    m.feature_index.push_back(static_cast<uint8_t>(f));
    m.mean.push_back(0);
    m.scale.push_back(1);
  }
  m.weights.assign(28 * 80, 0.5f);
  m.bias.assign(28, 0.f);
  EXPECT_NE(what_of([&] { m.serialize(); }).find("4096"), std::string::npos);
}

TEST(Classifier, OneVsOneVotesPickTheNearestClass) {
  const Model m = one_feature_model(0, {"paved", "gravel", "sand", "snow"}, 10.f, 2.f);
  Classifier clf(m, 1e300);
  double feats[kNumFeatures] = {};
  Classification r;
  for (int c = 0; c < 4; ++c) {
    feats[0] = 10.0 + 2.0 * c + 0.3;  // z = c + 0.15
    clf.classify(feats, r);
    EXPECT_EQ(r.class_id, c);
    EXPECT_EQ(r.reason, Reason::kOk);
    EXPECT_EQ(r.votes[c], 3);
    EXPECT_EQ(r.n_pairs, 6);
    EXPECT_GT(r.confidence, 0.0);
    EXPECT_LE(r.confidence, 1.0);
    EXPECT_DOUBLE_EQ(r.features[0], feats[0]);
  }
  EXPECT_EQ(r.difficulty, kDifficultyUnknown);  // "snow" is not in Table 4.4
}

TEST(Classifier, FeatureFarOutsideTrainingIsUnknownNotAGuess) {
  const Model m = one_feature_model(0, {"paved", "sand"}, 0.f, 1.f);
  Classifier clf(m, 10.0);
  double feats[kNumFeatures] = {};
  feats[0] = 55;
  Classification r;
  clf.classify(feats, r);
  EXPECT_EQ(r.class_id, kClassUnknown);
  EXPECT_EQ(r.reason, Reason::kOutOfRange);
  EXPECT_NE(std::string(r.reason_detail).find("S1M1"), std::string::npos);
}

TEST(Difficulty, Table4_4Mapping) {
  EXPECT_EQ(difficulty_for_class_name("sand"), kDifficultyHigh);
  EXPECT_EQ(difficulty_for_class_name("Gravel"), kDifficultyMedium);
  EXPECT_EQ(difficulty_for_class_name("paved"), kDifficultyLow);
  EXPECT_EQ(difficulty_for_class_name("CONCRETE"), kDifficultyUnknown);
}

TEST(ModelVersions, ShippedSimulatorModelStillLoadsAndRoundTripsAsVersion1) {
  const std::string path = POLIBOT_SOURCE_DIR "/onboard/proprio/models/terrain_default.pbtm";
  std::ifstream in(path, std::ios::binary);
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                   std::istreambuf_iterator<char>());
  const Model m = Model::load(path);
  EXPECT_FALSE(m.uses_spectral());
  EXPECT_EQ(m.serialize(), bytes);  // byte-identical: version 1 is still what it writes
  EXPECT_EQ(m.byte_size(), bytes.size());
  EXPECT_EQ(bytes[4], Model::kVersionMoments);
  m.check_compatible(signals_from_inputs(kAllInputs), 200, 100, 100.0, path);
}

TEST(ModelVersions, SpectralFeaturesAreVersion2AndCheckTheirDefinition) {
  Model m = one_feature_model(kNumMomentFeatures + 5 * kNumSpectral + 2, {"a", "b", "c"}, 1.f, 2.f);
  m.spectral_def_crc = spectral_definition_crc();
  const std::vector<uint8_t> bytes = m.serialize();
  EXPECT_EQ(bytes[4], Model::kVersionSpectral);
  EXPECT_EQ(m.byte_size(), bytes.size());
  const Model back = Model::parse(bytes, "mem");
  EXPECT_EQ(back.feature_index, m.feature_index);
  EXPECT_EQ(back.spectral_def_crc, m.spectral_def_crc);
  char name[8];
  feature_name(m.feature_index[0], name);
  EXPECT_STREQ(name, "S6F3");
  EXPECT_EQ(parse_feature_name("S6F3"), m.feature_index[0]);
  EXPECT_EQ(parse_feature_name("S6F9"), -1);
  back.check_compatible(signals_from_inputs(kAllInputs), 200, 100, 100.0, "mem");
  Model other = back;
  other.spectral_def_crc ^= 1;
  EXPECT_NE(what_of([&] {
              other.check_compatible(signals_from_inputs(kAllInputs), 200, 100, 100.0, "mem");
            }).find("spectral"),
            std::string::npos);
}
