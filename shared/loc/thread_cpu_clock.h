#pragma once

// The localizer's stage clock for measurements on a shared machine (Localizer::Create takes any
// core::Clock): the calling thread's CPU time (core::ThreadCpuNs), what a query costs on one core
// whatever else the machine runs (a descheduled thread's wait would count in wall time).

#include "shared/core/time.h"

namespace longmap::loc {

class ThreadCpuClock final : public core::Clock {
 public:
  core::TimeNs NowNs() const override;
};

}  // namespace longmap::loc
