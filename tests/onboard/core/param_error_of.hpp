#pragma once
// Test helper: the ParamError message a call throws ("" when it throws none).
#include <functional>
#include <string>

#include "polibot/core/params.hpp"

inline std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const polibot::core::ParamError& e) {
    return e.what();
  }
  return "";
}
