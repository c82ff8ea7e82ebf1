#pragma once

// Pinning and real-time scheduling of the pipeline threads, and memory locking. Each call applies
// what it can and says what it could not: a daemon without CAP_SYS_NICE (or LimitRTPRIO) still
// runs, with normal scheduling, after one clear log line per thread.

#include <string>

#include "daemon/daemon_options.h"
#include "shared/core/status.h"

namespace longmap::daemon {

struct ThreadSetupResult {
  bool pinned = false;    // affinity set as configured (or none configured)
  bool realtime = false;  // SCHED_FIFO at the configured priority (false when priority is 0)
  std::string message;    // what failed, "" when everything applied
};

// Names the calling thread (`name`, at most 15 characters shown by top/ps), pins it to
// options.cpus and sets SCHED_FIFO at options.priority. Logs one warning when something is not
// permitted; never fails the caller.
ThreadSetupResult ApplyThreadOptions(const std::string& name, const ThreadOptions& options);

// mlockall(MCL_CURRENT | MCL_FUTURE): page faults on a locked process never hit the disk.
core::Status LockMemory();

}  // namespace longmap::daemon
