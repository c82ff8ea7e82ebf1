#include "shared/loc/thread_cpu_clock.h"

#include "shared/core/resource_usage.h"

namespace longmap::loc {

core::TimeNs ThreadCpuClock::NowNs() const { return core::ThreadCpuNs(); }

}  // namespace longmap::loc
