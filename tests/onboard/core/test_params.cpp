#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "param_error_of.hpp"
#include "polibot/core/params.hpp"

using polibot::core::ParamError;
using polibot::core::ParamReader;

TEST(Params, ReadsTypedValuesAndDefaults) {
  auto r = ParamReader::from_string("window_s: 2.0\nhop: 50\nname: abc\nflag: true\n", "t.yaml");
  EXPECT_DOUBLE_EQ(r.get_double("window_s", 0.1, 10), 2.0);
  EXPECT_EQ(r.get_int("hop", 1, 100), 50);
  EXPECT_EQ(r.get_string("name"), "abc");
  EXPECT_TRUE(r.get_bool("flag"));
  EXPECT_EQ(r.get_int("missing_optional", 0, 10, 7), 7);
  EXPECT_NO_THROW(r.finish());
}

TEST(Params, UnknownKeyIsAnErrorNamingIt) {
  auto r = ParamReader::from_string("a: 1\nwindw_s: 2\n", "p.yaml");
  r.get_int("a", 0, 5);
  const std::string msg = error_of([&] { r.finish(); });
  EXPECT_NE(msg.find("windw_s"), std::string::npos) << msg;
  EXPECT_NE(msg.find("p.yaml"), std::string::npos) << msg;
}

TEST(Params, OutOfRangeNamesKeyAndRange) {
  auto r = ParamReader::from_string("rate_hz: 5000\n", "p.yaml");
  const std::string msg = error_of([&] { r.get_double("rate_hz", 1, 1000); });
  EXPECT_NE(msg.find("rate_hz"), std::string::npos) << msg;
  EXPECT_NE(msg.find("out of range"), std::string::npos) << msg;
}

TEST(Params, WrongTypeIsAnError) {
  auto r = ParamReader::from_string("rate_hz: fast\n", "p.yaml");
  const std::string msg = error_of([&] { r.get_double("rate_hz", 1, 1000); });
  EXPECT_NE(msg.find("expected a number"), std::string::npos) << msg;
}

TEST(Params, MissingRequiredIsAnError) {
  auto r = ParamReader::from_string("x: 1\n", "p.yaml");
  const std::string msg = error_of([&] { r.get_string("model_file"); });
  EXPECT_NE(msg.find("model_file"), std::string::npos);
  EXPECT_NE(msg.find("missing"), std::string::npos);
}

TEST(Params, NestedKeysReportFullPath) {
  auto r = ParamReader::from_string("svm:\n  c: -1\n", "p.yaml");
  auto svm = r.child("svm");
  const std::string msg = error_of([&] { svm.get_double("c", 0.0, 100.0); });
  EXPECT_NE(msg.find("svm.c"), std::string::npos) << msg;
}

TEST(Params, EnumRejectsOtherValues) {
  auto r = ParamReader::from_string("mode: turbo\n", "p.yaml");
  const std::string msg = error_of([&] { r.get_enum("mode", {"realtime", "lockstep"}); });
  EXPECT_NE(msg.find("realtime"), std::string::npos) << msg;
}

TEST(Params, NanIsRejected) {
  auto r = ParamReader::from_string("gain: .nan\n", "p.yaml");
  EXPECT_THROW(r.get_double("gain", -1e9, 1e9), ParamError);
}

TEST(Params, ListLengthChecked) {
  auto r = ParamReader::from_string("goal: [1.0, 2.0, 3.0]\n", "p.yaml");
  EXPECT_THROW(r.get_double_list("goal", -1e6, 1e6, 2), ParamError);
}

TEST(Params, MissingFileAndSyntaxErrorsAreClear) {
  const std::string msg = error_of([] { ParamReader::from_file("/nonexistent/x.yaml"); });
  EXPECT_NE(msg.find("cannot open"), std::string::npos);
  EXPECT_THROW(ParamReader::from_string("a: [1, 2\n", "bad.yaml"), ParamError);
}

TEST(Params, RelativePathsResolveAgainstTheFile) {
  const std::string path = testing::TempDir() + "/params_rel.yaml";
  std::ofstream(path) << "model: models/m.bin\n";
  auto r = ParamReader::from_file(path);
  EXPECT_EQ(r.get_path("model"), testing::TempDir() + "models/m.bin");
}
