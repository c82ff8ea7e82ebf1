#pragma once

// Tier 1 of the error policy: a broken invariant is a bug. LONGMAP_CHECK aborts with file, line
// and message in every build type (unlike assert), because a silently wrong pose is worse than a
// crash a supervisor restarts. Never use it on input data: that is what Status is for.

#include <string>

namespace longmap::core::internal {
[[noreturn]] void CheckFailed(const char* file, int line, const char* condition,
                              const std::string& message);
}  // namespace longmap::core::internal

#define LONGMAP_CHECK(condition, ...)                                                          \
  do {                                                                                         \
    if (!(condition)) {                                                                        \
      ::longmap::core::internal::CheckFailed(__FILE__, __LINE__, #condition,                   \
                                             ::std::string(__VA_ARGS__));                      \
    }                                                                                          \
  } while (0)
