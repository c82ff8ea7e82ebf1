#include "daemon/thread_setup.h"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>

#include "shared/core/log.h"

namespace longmap::daemon {

ThreadSetupResult ApplyThreadOptions(const std::string& name, const ThreadOptions& options) {
  ThreadSetupResult result;
  pthread_setname_np(pthread_self(), name.substr(0, 15).c_str());

  result.pinned = true;
  if (!options.cpus.empty()) {
    cpu_set_t set;
    CPU_ZERO(&set);
    for (int cpu : options.cpus) CPU_SET(cpu, &set);
    const int err = pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
    if (err != 0) {
      result.pinned = false;
      result.message =
          "cannot pin to the configured CPUs (" + std::string(std::strerror(err)) + ")";
    }
  }
  if (options.priority > 0) {
    sched_param param{};
    param.sched_priority = options.priority;
    const int err = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
    if (err == 0) {
      result.realtime = true;
    } else {
      if (!result.message.empty()) result.message += "; ";
      result.message += "SCHED_FIFO " + std::to_string(options.priority) + " not permitted (" +
                        std::strerror(err) +
                        "; needs CAP_SYS_NICE or LimitRTPRIO), running with normal scheduling";
    }
  }
  if (!result.message.empty()) {
    LONGMAP_LOG_WARN("thread {}: {}", name, result.message);
  } else {
    LONGMAP_LOG_DEBUG("thread {}: cpus {} priority {}", name, options.cpus.size(),
                      options.priority);
  }
  return result;
}

core::Status LockMemory() {
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    return core::FailedPrecondition(std::string("mlockall failed: ") + std::strerror(errno) +
                                    " (needs CAP_IPC_LOCK or LimitMEMLOCK=infinity)");
  }
  return core::Status::Ok();
}

}  // namespace longmap::daemon
