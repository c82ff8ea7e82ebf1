#pragma once

// The daemon's side of the systemd service protocol (sd_notify through libsystemd): READY=1 once
// the map is loaded and sensors stream, WATCHDOG=1 from the output loop while the pipeline makes
// progress, STATUS= lines for `systemctl status`, RELOADING=1 / READY=1 around a map reload, and
// STOPPING=1 on shutdown. Outside systemd (no NOTIFY_SOCKET) every call is a no-op; a failed send
// is logged once, never fatal (ipc.md 3: sd_notify returns -ECONNREFUSED without a listener).

#include <atomic>
#include <string>

#include "shared/core/time.h"

namespace longmap::daemon {

class Notifier {
 public:
  Notifier();

  void Ready(const std::string& status);
  // Only once Ready() was sent: startup is TimeoutStartSec's business.
  void Watchdog();
  void Status(const std::string& status);
  void Reloading();
  void Stopping(const std::string& status);

  // WATCHDOG_USEC when the watchdog is enabled for this process, else 0.
  core::TimeNs watchdog_period_ns() const { return watchdog_period_ns_; }

 private:
  void Send(const std::string& message);

  core::TimeNs watchdog_period_ns_ = 0;
  std::atomic<bool> ready_{false};  // systemd's watchdog runs from READY=1 on
  std::atomic<bool> warned_{false};
};

}  // namespace longmap::daemon
