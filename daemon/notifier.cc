#include "daemon/notifier.h"

#include <systemd/sd-daemon.h>

#include <cstring>

#include "shared/core/log.h"

namespace longmap::daemon {

Notifier::Notifier() {
  uint64_t usec = 0;
  if (sd_watchdog_enabled(0, &usec) > 0) {
    watchdog_period_ns_ = static_cast<core::TimeNs>(usec) * core::kNsPerMicrosecond;
  }
}

void Notifier::Send(const std::string& message) {
  const int r = sd_notify(0, message.c_str());
  if (r < 0 && !warned_.exchange(true)) {
    LONGMAP_LOG_WARN("sd_notify failed ({}): is the NOTIFY_SOCKET listener gone?",
                     std::strerror(-r));
  }
}

void Notifier::Ready(const std::string& status) {
  Send("READY=1\nSTATUS=" + status);
  ready_.store(true, std::memory_order_release);
}
void Notifier::Watchdog() {
  if (ready_.load(std::memory_order_acquire)) Send("WATCHDOG=1");
}
void Notifier::Status(const std::string& status) { Send("STATUS=" + status); }
void Notifier::Reloading() { Send("RELOADING=1"); }
void Notifier::Stopping(const std::string& status) { Send("STOPPING=1\nSTATUS=" + status); }

}  // namespace longmap::daemon
