#pragma once
// What a call's lirf::Error says, for tests that check which error a bad input gets.
#include <string>

#include "lirf/core/error.hpp"

inline std::string error_text(const auto& f) {
  try {
    f();
  } catch (const lirf::Error& e) {
    return e.what();
  }
  return "<no lirf::Error>";
}

inline bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }
