// Thread pinning, naming and real-time scheduling (daemon/thread_setup.h), checked by reading
// back what the kernel applied. Each case runs on a fresh thread (or a forked child, for the
// unprivileged path) so the test process keeps its own scheduling.

#include "daemon/thread_setup.h"

#include <pthread.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <functional>
#include <string>
#include <thread>

#include <gtest/gtest.h>

namespace longmap::daemon {
namespace {

void OnNewThread(const std::function<void()>& body) {
  std::thread thread(body);
  thread.join();
}

std::string ThreadName() {
  char name[16] = {};
  pthread_getname_np(pthread_self(), name, sizeof(name));
  return name;
}

TEST(ThreadSetupTest, PinsNamesAndKeepsNormalSchedulingAtPriorityZero) {
  OnNewThread([] {
    ThreadOptions options;
    options.cpus = {0};
    const ThreadSetupResult result = ApplyThreadOptions("longmap-vio-thread", options);
    EXPECT_TRUE(result.pinned);
    EXPECT_FALSE(result.realtime);
    EXPECT_EQ(result.message, "");
    cpu_set_t set;
    CPU_ZERO(&set);
    ASSERT_EQ(pthread_getaffinity_np(pthread_self(), sizeof(set), &set), 0);
    EXPECT_EQ(CPU_COUNT(&set), 1);
    EXPECT_TRUE(CPU_ISSET(0, &set));
    EXPECT_EQ(ThreadName(), "longmap-vio-thr");  // the kernel keeps 15 characters
    int policy = -1;
    sched_param param{};
    ASSERT_EQ(pthread_getschedparam(pthread_self(), &policy, &param), 0);
    EXPECT_EQ(policy, SCHED_OTHER);
  });
}

TEST(ThreadSetupTest, NoCpusLeavesTheAffinityAlone) {
  cpu_set_t before;
  CPU_ZERO(&before);
  ASSERT_EQ(sched_getaffinity(0, sizeof(before), &before), 0);
  OnNewThread([&before] {
    const ThreadSetupResult result = ApplyThreadOptions("free", ThreadOptions{});
    EXPECT_TRUE(result.pinned);
    cpu_set_t set;
    CPU_ZERO(&set);
    ASSERT_EQ(pthread_getaffinity_np(pthread_self(), sizeof(set), &set), 0);
    EXPECT_TRUE(CPU_EQUAL(&set, &before));
  });
}

TEST(ThreadSetupTest, AnAbsentCpuIsReportedAndTheThreadRunsOnUnpinned) {
  OnNewThread([] {
    cpu_set_t before;
    CPU_ZERO(&before);
    ASSERT_EQ(pthread_getaffinity_np(pthread_self(), sizeof(before), &before), 0);
    ThreadOptions options;
    options.cpus = {CPU_SETSIZE - 1};  // no machine here has 1024 CPUs
    const ThreadSetupResult result = ApplyThreadOptions("absent", options);
    EXPECT_FALSE(result.pinned);
    EXPECT_EQ(result.message.rfind("cannot pin to the configured CPUs (", 0), 0u) << result.message;
    cpu_set_t after;
    CPU_ZERO(&after);
    ASSERT_EQ(pthread_getaffinity_np(pthread_self(), sizeof(after), &after), 0);
    EXPECT_TRUE(CPU_EQUAL(&before, &after));
  });
}

TEST(ThreadSetupTest, SchedFifoAppliesWhenPermitted) {
  OnNewThread([] {
    ThreadOptions options;
    options.priority = 10;
    const ThreadSetupResult result = ApplyThreadOptions("rt", options);
    int policy = -1;
    sched_param param{};
    ASSERT_EQ(pthread_getschedparam(pthread_self(), &policy, &param), 0);
    if (result.realtime) {
      EXPECT_EQ(result.message, "");
      EXPECT_EQ(policy, SCHED_FIFO);
      EXPECT_EQ(param.sched_priority, 10);
    } else {
      // This machine does not allow it (a container without CAP_SYS_NICE): the message says so
      // and the thread keeps normal scheduling. The forced case is the next test.
      EXPECT_NE(result.message.find("SCHED_FIFO 10 not permitted"), std::string::npos) << result.message;
      EXPECT_EQ(policy, SCHED_OTHER);
    }
  });
}

// Without the privilege (RLIMIT_RTPRIO 0 and, when root, an unprivileged uid, which drops the
// capabilities), SCHED_FIFO fails with a message naming what is missing, and the thread runs on.
TEST(ThreadSetupTest, WithoutThePrivilegeSchedFifoIsReportedAndNormalSchedulingKept) {
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const rlimit none{0, 0};
    if (setrlimit(RLIMIT_RTPRIO, &none) != 0) _exit(10);
    if (geteuid() == 0 && setresuid(65534, 65534, 65534) != 0) _exit(11);
    ThreadOptions options;
    options.priority = 20;
    const ThreadSetupResult result = ApplyThreadOptions("rt-denied", options);
    if (result.realtime) _exit(12);
    if (result.message.find("SCHED_FIFO 20 not permitted") == std::string::npos) _exit(13);
    if (result.message.find("needs CAP_SYS_NICE or LimitRTPRIO") == std::string::npos) _exit(14);
    int policy = -1;
    sched_param param{};
    if (pthread_getschedparam(pthread_self(), &policy, &param) != 0 || policy != SCHED_OTHER) _exit(15);
    _exit(0);
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "10 setrlimit, 11 setresuid, 12 got SCHED_FIFO, 13-14 message, "
                                       "15 policy changed";
}

// mlockall in a child (it would lock the whole test process): with no RLIMIT_MEMLOCK and no
// privilege it fails with a message naming the missing capability; when it succeeds, the
// process's memory is locked (VmLck > 0 in /proc/self/status).
TEST(ThreadSetupTest, LockMemoryLocksOrSaysWhatIsMissing) {
  const auto run_child = [](bool drop_privilege) {
    const pid_t child = fork();
    if (child != 0) return child;
    if (drop_privilege) {
      const rlimit none{0, 0};
      if (setrlimit(RLIMIT_MEMLOCK, &none) != 0) _exit(10);
      if (geteuid() == 0 && setresuid(65534, 65534, 65534) != 0) _exit(11);
    }
    const core::Status locked = LockMemory();
    if (drop_privilege) {
      if (locked.ok()) _exit(12);
      if (locked.message().find("mlockall failed: ") != 0) _exit(13);
      if (locked.message().find("needs CAP_IPC_LOCK or LimitMEMLOCK=infinity") == std::string::npos) _exit(14);
      _exit(0);
    }
    if (!locked.ok()) _exit(20);  // the parent decides whether this uid may fail
    FILE* status = std::fopen("/proc/self/status", "r");
    if (status == nullptr) _exit(21);
    char line[256];
    long locked_kb = -1;
    while (std::fgets(line, sizeof(line), status) != nullptr) {
      if (std::sscanf(line, "VmLck: %ld kB", &locked_kb) == 1) break;
    }
    std::fclose(status);
    _exit(locked_kb > 0 ? 0 : 22);
  };
  for (const bool drop : {true, false}) {
    const pid_t child = run_child(drop);
    ASSERT_GE(child, 0);
    int status = 0;
    ASSERT_EQ(waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFEXITED(status));
    const int code = WEXITSTATUS(status);
    if (!drop && code == 20 && geteuid() != 0) continue;  // an unprivileged run cannot lock
    EXPECT_EQ(code, 0) << (drop ? "unprivileged" : "privileged") << " child: 10-11 dropping, 12-14 "
                       << "message, 20 lock failed as root, 21-22 VmLck";
  }
}

}  // namespace
}  // namespace longmap::daemon
