// Issue 16: a key given twice in a YAML parameter file is an error naming the key (yaml-cpp keeps
// both and the lookup silently took the first).
#include <gtest/gtest.h>

#include "polibot/core/params.hpp"

using polibot::core::ParamError;
using polibot::core::ParamReader;

TEST(ParamsHostile, DuplicateKeyIsAnErrorNamingIt) {
  try {
    ParamReader::from_string("a: 1\nb: 2\na: 3\n", "dup.yaml");
    FAIL() << "duplicate key accepted";
  } catch (const ParamError& e) {
    EXPECT_NE(std::string(e.what()).find("'a'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("twice"), std::string::npos) << e.what();
  }
}

TEST(ParamsHostile, NestedDuplicateKeyNamesTheFullKey) {
  try {
    ParamReader::from_string("drive:\n  max_speed_m_s: 1\n  max_speed_m_s: 2\n", "dup.yaml");
    FAIL() << "duplicate key accepted";
  } catch (const ParamError& e) {
    EXPECT_NE(std::string(e.what()).find("drive.max_speed_m_s"), std::string::npos) << e.what();
  }
}
