#pragma once

// Numbers in error messages, shortest round-trip form: "8", "0.5", "1e-05" (not "8.000000").

#include <charconv>
#include <string>

namespace longmap::features::internal {

inline std::string FormatNumber(double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

}  // namespace longmap::features::internal
