#include "drivers/usb_imu/zr300_imu_source.h"

#include <chrono>

namespace longmap::drivers::usb_imu {

Zr300ImuSource::Zr300ImuSource(MotionModuleOptions options, MotionModuleEnvironment environment)
    : options_(std::move(options)), env_(std::move(environment)) {}

Zr300ImuSource::~Zr300ImuSource() { Stop(); }

void Zr300ImuSource::InterruptibleSleep(core::TimeNs duration_ns) {
  std::unique_lock<std::mutex> lock(mutex_);
  wake_.wait_for(lock, std::chrono::nanoseconds(duration_ns), [this] { return stop_.load(); });
}

core::Status Zr300ImuSource::Start(SensorSink* sink) {
  if (running_) return core::FailedPrecondition("Zr300ImuSource::Start: already started");
  if (sink == nullptr) return core::InvalidArgument("Zr300ImuSource::Start: sink is null");
  if (env_.usb == nullptr || env_.clock == nullptr) {
    return core::InvalidArgument("Zr300ImuSource: environment needs a USB backend and a clock");
  }
  MotionModuleEnvironment env = env_;
  if (!env.sleep) env.sleep = [this](core::TimeNs d) { InterruptibleSleep(d); };
  LONGMAP_ASSIGN_OR_RETURN(reader_, MotionModuleReader::Create(options_, env, sink));
  sink_ = sink;
  stop_ = false;
  thread_ = std::thread(&Zr300ImuSource::Run, this);
  running_ = true;
  return core::Status::Ok();
}

void Zr300ImuSource::Run() {
  StreamHealth reported = StreamHealth::kStopped;
  while (!stop_) {
    if (reconnect_.exchange(false)) reader_->Shutdown();
    const core::TimeNs wait_ns = reader_->RunOnce();
    const StreamHealth health = reader_->Status().front().health;
    if (health != reported) {
      reported = health;
      sink_->OnHealthChange("accel", health);
      sink_->OnHealthChange("gyro", health);
    }
    if (wait_ns > 0 && !stop_) InterruptibleSleep(wait_ns);
  }
  reader_->Shutdown();
}

void Zr300ImuSource::Stop() {
  if (!running_) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  env_.usb->InterruptEventHandler();
  thread_.join();
  running_ = false;
}

void Zr300ImuSource::Reconnect() {
  reconnect_ = true;
  env_.usb->InterruptEventHandler();
}

std::vector<StreamStatus> Zr300ImuSource::Status() const {
  if (reader_ == nullptr) return {};
  return reader_->Status();
}

}  // namespace longmap::drivers::usb_imu
