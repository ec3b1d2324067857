// The shortest decimal that reads back to the same double, for messages that print a value against its bound: with
// six digits (the stream default) 1.0000000000000002 prints as 1 and "1 must be in [0, 1]" contradicts itself.
// ROS-free, header-only.
#pragma once

#include <charconv>
#include <string>

namespace kt_cosserat_sim {

// "0.1", "70000", "1.0000000000000002", "1e+300", "inf", "-inf", "nan".
inline std::string shortestDecimal(double value) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

}  // namespace kt_cosserat_sim
