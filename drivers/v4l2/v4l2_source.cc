#include "drivers/v4l2/v4l2_source.h"

#include <chrono>
#include <set>

namespace longmap::drivers::v4l2 {

V4l2CameraSource::V4l2CameraSource(std::vector<V4l2CameraOptions> cameras,
                                   V4l2Environment environment)
    : options_(std::move(cameras)), env_(std::move(environment)) {}

V4l2CameraSource::~V4l2CameraSource() { Stop(); }

core::Status V4l2CameraSource::Start(SensorSink* sink) {
  if (running_) return core::FailedPrecondition("V4l2CameraSource::Start: already started");
  if (sink == nullptr) return core::InvalidArgument("V4l2CameraSource::Start: sink is null");
  if (env_.syscalls == nullptr || env_.clock == nullptr) {
    return core::InvalidArgument("V4l2CameraSource: environment needs syscalls and a clock");
  }
  if (options_.empty()) return core::InvalidArgument("V4l2CameraSource: no cameras configured");
  std::set<std::string> labels;
  for (const V4l2CameraOptions& o : options_) {
    if (!labels.insert(o.label).second) {
      return core::InvalidArgument("V4l2CameraSource: camera label '" + o.label + "' used twice");
    }
  }
  std::vector<std::unique_ptr<Worker>> workers;
  for (const V4l2CameraOptions& o : options_) {
    auto worker = std::make_unique<Worker>();
    LONGMAP_ASSIGN_OR_RETURN(worker->camera, V4l2Camera::Create(o, env_));
    worker->snapshot = worker->camera->Status();
    workers.push_back(std::move(worker));
  }
  sink_ = sink;
  stop_ = false;
  workers_ = std::move(workers);
  for (auto& worker : workers_)
    worker->thread = std::thread(&V4l2CameraSource::Run, this, worker.get());
  running_ = true;
  return core::Status::Ok();
}

void V4l2CameraSource::Run(Worker* worker) {
  StreamHealth reported = StreamHealth::kStopped;
  const auto on_frame = [this](CameraFrame&& frame) { sink_->OnCameraFrame(std::move(frame)); };
  while (!stop_) {
    if (worker->reconnect.exchange(false)) worker->camera->Close();
    const core::TimeNs wait_ns = worker->camera->Step(on_frame);
    const StreamStatus status = worker->camera->Status();
    if (status.health != reported) {
      reported = status.health;
      sink_->OnHealthChange(status.name, status.health);
    }
    std::unique_lock<std::mutex> lock(mutex_);
    worker->snapshot = status;
    if (wait_ns > 0) {
      wake_.wait_for(lock, std::chrono::nanoseconds(wait_ns),
                     [&] { return stop_.load() || worker->reconnect.load(); });
    }
  }
  worker->camera->Close();
  std::lock_guard<std::mutex> lock(mutex_);
  worker->snapshot = worker->camera->Status();
}

void V4l2CameraSource::Stop() {
  if (!running_) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  for (auto& worker : workers_) worker->thread.join();
  running_ = false;
}

void V4l2CameraSource::Reconnect() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto& worker : workers_) worker->reconnect = true;
  }
  wake_.notify_all();
}

std::vector<StreamStatus> V4l2CameraSource::Status() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<StreamStatus> out;
  for (const auto& worker : workers_) out.push_back(worker->snapshot);
  return out;
}

}  // namespace longmap::drivers::v4l2
