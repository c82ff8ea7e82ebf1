#pragma once

// The sensor thread's end of the pipeline: a drivers::SensorSink that turns a source's callbacks
// into iceoryx samples. Stereo frames are bundled (drivers::FrameSynchronizer: same instant, IMU
// clock) and copied once, straight from the driver's buffer into a loaned shared-memory chunk;
// IMU samples go out in batches, and the pending batch always goes out before a frame, so VIO
// has a frame's IMU before the frame.

#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "iceoryx_posh/popo/publisher.hpp"

#include "daemon/daemon_options.h"
#include "daemon/pipeline_stats.h"
#include "daemon/topics.h"
#include "drivers/frame_synchronizer.h"
#include "drivers/sensor_source.h"
#include "shared/core/status.h"
#include "shared/sensors/rig.h"

namespace longmap::daemon {

class SensorPublisher final : public drivers::SensorSink {
 public:
  // block: see MakePublisherOptions (replay at rate 0). Fails when the rig's cameras cannot be
  // bundled (drivers::FrameSynchronizerOptions::Validate).
  static core::Expected<std::unique_ptr<SensorPublisher>> Create(const DaemonOptions& options,
                                                                 const sensors::Rig& rig,
                                                                 bool block, PipelineStats* stats);

  void OnCameraFrame(drivers::CameraFrame&& frame) override;
  void OnImu(const drivers::ImuMeasurement& measurement) override;
  void OnHealthChange(const std::string& stream, drivers::StreamHealth health) override;

  // Both topics have their pipeline subscribers (iceoryx matching takes ~100 ms).
  bool Matched() const { return frames_.hasSubscribers() && imu_.hasSubscribers(); }

 private:
  SensorPublisher(const DaemonOptions& options, const sensors::Rig& rig, bool block,
                  PipelineStats* stats, drivers::FrameSynchronizer synchronizer);

  // The source's threads are its own: each gets threads.sensor on its first call.
  void ApplyThreadOptionsOnce();                           // mutex_ held
  void PublishImuBatch();                                  // mutex_ held
  void PublishBundle(const drivers::FrameBundle& bundle);  // mutex_ held

  const ThreadOptions thread_options_;
  std::vector<std::thread::id> configured_threads_;
  const int imu_batch_size_;
  const int num_cameras_;
  PipelineStats* stats_;
  iox::popo::Publisher<FrameMsg> frames_;
  iox::popo::Publisher<ImuBatchMsg> imu_;
  std::mutex mutex_;  // a source may call from one thread per stream
  drivers::FrameSynchronizer synchronizer_;
  std::vector<drivers::FrameBundle> bundles_;
  std::vector<ImuSampleMsg> pending_imu_;
  uint64_t frame_sequence_ = 0;
  uint64_t imu_sequence_ = 0;
  bool warned_loan_ = false;
  bool warned_size_ = false;
};

}  // namespace longmap::daemon
