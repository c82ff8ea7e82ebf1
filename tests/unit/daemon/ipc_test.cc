// The iceoryx side of the daemon against an embedded RouDi (ipc.md 1.5): the RouDi check, and the
// bounded queues with their drop counting. Holds the ctest RESOURCE_LOCK "iceoryx".

#include "daemon/ipc.h"

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <filesystem>
#include <thread>

#include <gtest/gtest.h>

#include "iceoryx_hoofs/log/logmanager.hpp"
#include "iceoryx_posh/iceoryx_posh_config.hpp"
#include "iceoryx_posh/internal/roudi/roudi.hpp"
#include "iceoryx_posh/popo/publisher.hpp"
#include "iceoryx_posh/popo/subscriber.hpp"
#include "iceoryx_posh/roudi/iceoryx_roudi_components.hpp"
#include "iceoryx_posh/runtime/posh_runtime_single_process.hpp"

#include "daemon/sequence_tracker.h"
#include "daemon/topics.h"

namespace longmap::daemon {
namespace {

class EmbeddedRoudi : public ::testing::Environment {
 public:
  void SetUp() override {
    iox::log::LogManager::GetLogManager().SetDefaultLogLevel(iox::log::LogLevel::kWarn);
    iox::mepoo::MePooConfig pools;
    pools.addMemPool({1024, 200});
    pools.addMemPool({16384, 20});
    config_.m_sharedMemorySegments.push_back({"root", "root", pools});
    components_ = std::make_unique<iox::roudi::IceOryxRouDiComponents>(config_);
    roudi_ = std::make_unique<iox::roudi::RouDi>(
        components_->rouDiMemoryManager, components_->portManager,
        iox::roudi::RouDi::RoudiStartupParameters{iox::roudi::MonitoringMode::OFF, false});
    runtime_ = std::make_unique<iox::runtime::PoshRuntimeSingleProcess>("daemon_ipc_test");
  }
  void TearDown() override {
    runtime_.reset();
    roudi_.reset();
    components_.reset();
  }

 private:
  iox::RouDiConfig_t config_;
  std::unique_ptr<iox::roudi::IceOryxRouDiComponents> components_;
  std::unique_ptr<iox::roudi::RouDi> roudi_;
  std::unique_ptr<iox::runtime::PoshRuntimeSingleProcess> runtime_;
};
const auto* const kEnvironment = ::testing::AddGlobalTestEnvironment(new EmbeddedRoudi);

template <typename Pub, typename Sub>
bool WaitMatched(const Pub& pub, const Sub& sub) {
  for (int i = 0; i < 300; ++i) {
    if (pub.hasSubscribers() && sub.getSubscriptionState() == iox::SubscribeState::SUBSCRIBED) {
      return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

TEST(IpcQueueTest, OverflowDropsTheOldestAndTheGapsCountThem) {
  iox::popo::Publisher<OdometryMsg> pub(Service("ipc_test", "overflow"),
                                        MakePublisherOptions(false));
  iox::popo::Subscriber<OdometryMsg> sub(Service("ipc_test", "overflow"),
                                         MakeSubscriberOptions(4, false));
  ASSERT_TRUE(WaitMatched(pub, sub));
  for (uint64_t s = 1; s <= 10; ++s) {
    OdometryMsg m{};
    m.sequence = s;
    ASSERT_FALSE(pub.publishCopyOf(m).has_error());
  }
  SequenceTracker tracker;
  std::vector<uint64_t> received;
  while (true) {
    auto taken = sub.take();
    if (taken.has_error()) break;
    received.push_back(taken.value()->sequence);
    tracker.Observe(taken.value()->sequence);
  }
  // A queue of 4 keeps the newest 4 of 10; the 6 lost are exactly the gap.
  EXPECT_EQ(received, (std::vector<uint64_t>{7, 8, 9, 10}));
  EXPECT_EQ(tracker.dropped(), 6u);
}

TEST(IpcQueueTest, BlockingQueuesLoseNothing) {
  iox::popo::Publisher<OdometryMsg> pub(Service("ipc_test", "blocking"),
                                        MakePublisherOptions(true));
  iox::popo::Subscriber<OdometryMsg> sub(Service("ipc_test", "blocking"),
                                         MakeSubscriberOptions(2, true));
  ASSERT_TRUE(WaitMatched(pub, sub));
  constexpr uint64_t kCount = 50;
  std::thread producer([&] {
    for (uint64_t s = 1; s <= kCount; ++s) {
      OdometryMsg m{};
      m.sequence = s;
      pub.publishCopyOf(m).or_else([](auto) { FAIL() << "publish failed"; });
    }
  });
  SequenceTracker tracker;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (tracker.received() < kCount && std::chrono::steady_clock::now() < deadline) {
    auto taken = sub.take();
    if (taken.has_error()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));  // a slow consumer
      continue;
    }
    tracker.Observe(taken.value()->sequence);
  }
  producer.join();
  EXPECT_EQ(tracker.received(), kCount);
  EXPECT_EQ(tracker.dropped(), 0u);
  EXPECT_EQ(tracker.last(), kCount);
}

class RoudiSocketTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = (std::filesystem::temp_directory_path() /
             ("longmap_roudi_test_" + std::to_string(getpid())))
                .string();
    std::filesystem::remove(path_);
  }
  void TearDown() override { std::filesystem::remove(path_); }
  int Bind() const {
    const int fd = socket(AF_UNIX, SOCK_DGRAM, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::snprintf(a.sun_path, sizeof(a.sun_path), "%s", path_.c_str());
    EXPECT_EQ(bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)), 0);
    return fd;
  }
  std::string path_;
};

TEST_F(RoudiSocketTest, ALiveListenerIsReachableAStaleSocketFileIsNot) {
  EXPECT_FALSE(RoudiReachable(path_));  // nothing there
  const int fd = Bind();
  EXPECT_TRUE(RoudiReachable(path_));
  close(fd);
  ASSERT_TRUE(std::filesystem::exists(path_));  // what a SIGKILLed RouDi leaves behind
  EXPECT_FALSE(RoudiReachable(path_));
}

TEST_F(RoudiSocketTest, WaitForRoudiTimesOutWithAClearMessage) {
  RoudiOptions options;
  options.socket_path = path_;
  options.wait_timeout_s = 0.2;
  const core::Status status = WaitForRoudi(options);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.message(),
            "RouDi is not running (no listener on " + path_ +
                " after 0.200000 s): start it first, e.g. `iox-roudi -c config/roudi.toml` or "
                "`systemctl start iceoryx-roudi`");
}

}  // namespace
}  // namespace longmap::daemon
