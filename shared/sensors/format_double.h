#pragma once

// Number formatting for the messages of the sensors library. Internal: include only from
// shared/sensors/*.cc. (A candidate for shared/core/text.h, which has only the parsing side.)

#include <charconv>
#include <cmath>
#include <string>

namespace longmap::sensors::internal {

// Shortest text that reads back as the same double ("458.654", not "458.65399999999999").
inline std::string FormatDouble(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buf[32];
  const auto result = std::to_chars(buf, buf + sizeof(buf), value);
  return std::string(buf, result.ptr);
}

}  // namespace longmap::sensors::internal
