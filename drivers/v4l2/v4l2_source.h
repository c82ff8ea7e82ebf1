#pragma once

// V4L2 cameras as a SensorSource: one thread per camera, each running V4l2Camera::Step in a loop.
// Status() reads a snapshot the camera thread publishes after every step, so it never races the
// camera's own counters.

#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "drivers/sensor_source.h"
#include "drivers/v4l2/v4l2_camera.h"

namespace longmap::drivers::v4l2 {

class V4l2CameraSource final : public SensorSource {
 public:
  V4l2CameraSource(std::vector<V4l2CameraOptions> cameras, V4l2Environment environment);
  ~V4l2CameraSource() override;

  core::Status Start(SensorSink* sink) override;
  void Stop() override;
  void Reconnect() override;
  std::vector<StreamStatus> Status() const override;

 private:
  struct Worker {
    std::unique_ptr<V4l2Camera> camera;
    std::thread thread;
    StreamStatus snapshot;
    std::atomic<bool> reconnect{false};
  };
  void Run(Worker* worker);

  std::vector<V4l2CameraOptions> options_;
  V4l2Environment env_;
  std::vector<std::unique_ptr<Worker>> workers_;
  SensorSink* sink_ = nullptr;
  mutable std::mutex mutex_;  // guards the snapshots and wakes sleeping workers
  std::condition_variable wake_;
  std::atomic<bool> stop_{false};
  bool running_ = false;
};

}  // namespace longmap::drivers::v4l2
