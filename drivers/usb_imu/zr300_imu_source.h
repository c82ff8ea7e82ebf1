#pragma once

// The ZR300 motion module as a SensorSource: a dedicated event thread runs
// MotionModuleReader::RunOnce in a loop (libusb callbacks, and so the sink calls, happen there).
// Stop: set the flag, wake the thread (libusb_interrupt_event_handler, and the reconnect wait),
// and join; on its way out the thread cancels the transfers, waits for their callbacks and
// switches the module off (MotionModuleReader::Shutdown), so the handle has one owner throughout.

#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <thread>

#include "drivers/sensor_source.h"
#include "drivers/usb_imu/motion_module_reader.h"

namespace longmap::drivers::usb_imu {

class Zr300ImuSource final : public SensorSource {
 public:
  // `environment.sleep` may be empty: the source then sleeps with a wait Stop() can interrupt.
  Zr300ImuSource(MotionModuleOptions options, MotionModuleEnvironment environment);
  ~Zr300ImuSource() override;

  core::Status Start(SensorSink* sink) override;
  void Stop() override;
  void Reconnect() override;
  std::vector<StreamStatus> Status() const override;

  // Valid between Start and destruction.
  const MotionModuleReader* reader() const { return reader_.get(); }

 private:
  void Run();
  void InterruptibleSleep(core::TimeNs duration_ns);

  MotionModuleOptions options_;
  MotionModuleEnvironment env_;
  std::unique_ptr<MotionModuleReader> reader_;
  SensorSink* sink_ = nullptr;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> reconnect_{false};
  std::mutex mutex_;
  std::condition_variable wake_;
  bool running_ = false;
};

}  // namespace longmap::drivers::usb_imu
