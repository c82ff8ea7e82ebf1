#include "daemon/ipc.h"

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <thread>

#include "iceoryx_posh/runtime/posh_runtime.hpp"

#include "shared/core/log.h"
#include "shared/core/time.h"

namespace longmap::daemon {

bool RoudiReachable(const std::string& socket_path) {
  sockaddr_un address{};
  if (socket_path.size() >= sizeof(address.sun_path)) return false;
  const int fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return false;
  address.sun_family = AF_UNIX;
  std::memcpy(address.sun_path, socket_path.c_str(), socket_path.size() + 1);
  const bool ok = connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof(address)) == 0;
  close(fd);
  return ok;
}

core::Status WaitForRoudi(const RoudiOptions& options) {
  const core::TimeNs deadline_ns =
      core::MonotonicClock::Instance().NowNs() + core::SecondsToNs(options.wait_timeout_s);
  bool logged = false;
  while (true) {
    if (RoudiReachable(options.socket_path)) return core::Status::Ok();
    if (core::MonotonicClock::Instance().NowNs() >= deadline_ns) break;
    if (!logged) {
      LONGMAP_LOG_INFO("waiting up to {:.1f} s for RouDi at {}", options.wait_timeout_s,
                       options.socket_path);
      logged = true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return core::FailedPrecondition(
      "RouDi is not running (no listener on " + options.socket_path + " after " +
      std::to_string(options.wait_timeout_s) +
      " s): start it first, e.g. `iox-roudi -c config/roudi.toml` or `systemctl start "
      "iceoryx-roudi`");
}

void InitIceoryxRuntime(const std::string& name) {
  iox::runtime::PoshRuntime::initRuntime(
      iox::RuntimeName_t(iox::cxx::TruncateToCapacity, name.c_str()));
}

iox::capro::ServiceDescription Service(const std::string& service, const char* instance) {
  return iox::capro::ServiceDescription(
      iox::capro::IdString_t(iox::cxx::TruncateToCapacity, service.c_str()),
      iox::capro::IdString_t(iox::cxx::TruncateToCapacity, instance),
      iox::capro::IdString_t(iox::cxx::TruncateToCapacity, "v1"));
}

iox::popo::PublisherOptions MakePublisherOptions(bool block) {
  iox::popo::PublisherOptions options;
  options.historyCapacity = 0;
  options.subscriberTooSlowPolicy = block ? iox::popo::ConsumerTooSlowPolicy::WAIT_FOR_CONSUMER
                                          : iox::popo::ConsumerTooSlowPolicy::DISCARD_OLDEST_DATA;
  return options;
}

iox::popo::SubscriberOptions MakeSubscriberOptions(int queue_capacity, bool block) {
  iox::popo::SubscriberOptions options;
  options.queueCapacity = static_cast<uint64_t>(queue_capacity);
  options.historyRequest = 0;
  options.queueFullPolicy = block ? iox::popo::QueueFullPolicy::BLOCK_PRODUCER
                                  : iox::popo::QueueFullPolicy::DISCARD_OLDEST_DATA;
  return options;
}

}  // namespace longmap::daemon
