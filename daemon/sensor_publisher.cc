#include "daemon/sensor_publisher.h"

#include <algorithm>
#include <cstring>

#include "daemon/ipc.h"
#include "daemon/thread_setup.h"
#include "shared/core/log.h"

namespace longmap::daemon {
namespace {

drivers::FrameSynchronizerOptions SyncOptions(const sensors::Rig& rig) {
  drivers::FrameSynchronizerOptions o;
  o.num_cameras = std::min<int>(static_cast<int>(rig.cameras.size()), kMaxCameras);
  o.time_offset_ns = rig.time_offset_ns;
  return o;
}

int64_t NowNs() { return core::MonotonicClock::Instance().NowNs(); }

}  // namespace

core::Expected<std::unique_ptr<SensorPublisher>> SensorPublisher::Create(
    const DaemonOptions& options, const sensors::Rig& rig, bool block, PipelineStats* stats) {
  LONGMAP_ASSIGN_OR_RETURN(drivers::FrameSynchronizer synchronizer,
                           drivers::FrameSynchronizer::Create(SyncOptions(rig)));
  return std::unique_ptr<SensorPublisher>(
      new SensorPublisher(options, rig, block, stats, std::move(synchronizer)));
}

SensorPublisher::SensorPublisher(const DaemonOptions& options, const sensors::Rig& rig, bool block,
                                 PipelineStats* stats, drivers::FrameSynchronizer synchronizer)
    : thread_options_(options.threads.sensor),
      imu_batch_size_(options.queues.imu_batch_size),
      num_cameras_(std::min<int>(static_cast<int>(rig.cameras.size()), kMaxCameras)),
      stats_(stats),
      frames_(Service(options.topics.iceoryx_service, kFramesInstance),
              MakePublisherOptions(block)),
      imu_(Service(options.topics.iceoryx_service, kImuInstance), MakePublisherOptions(block)),
      synchronizer_(std::move(synchronizer)) {}

void SensorPublisher::ApplyThreadOptionsOnce() {
  const std::thread::id id = std::this_thread::get_id();
  if (std::find(configured_threads_.begin(), configured_threads_.end(), id) !=
      configured_threads_.end()) {
    return;
  }
  configured_threads_.push_back(id);
  ApplyThreadOptions("lm-sensor", thread_options_);
}

void SensorPublisher::OnImu(const drivers::ImuMeasurement& m) {
  if (!m.has_accel || !m.has_gyro) return;  // split streams are merged upstream (ImuMerger)
  std::lock_guard<std::mutex> lock(mutex_);
  ApplyThreadOptionsOnce();
  ImuSampleMsg s{};
  s.t_ns = m.t_ns;
  for (int i = 0; i < 3; ++i) {
    s.accel_mps2[i] = m.accel_mps2[i];
    s.gyro_radps[i] = m.gyro_radps[i];
  }
  pending_imu_.push_back(s);
  if (static_cast<int>(pending_imu_.size()) >= imu_batch_size_) PublishImuBatch();
}

void SensorPublisher::PublishImuBatch() {
  if (pending_imu_.empty()) return;
  auto loan = imu_.loan();
  if (loan.has_error()) {
    // A full pool loses samples, not the process; VIO sees the gap in the sequence.
    ++imu_sequence_;
    pending_imu_.clear();
    return;
  }
  auto& sample = loan.value();
  sample->sequence = ++imu_sequence_;
  sample->count = static_cast<int32_t>(pending_imu_.size());
  std::copy(pending_imu_.begin(), pending_imu_.end(), sample->samples);
  sample->published_ns = NowNs();
  sample.publish();
  stats_->imu_batches_in.fetch_add(1, std::memory_order_relaxed);
  pending_imu_.clear();
}

void SensorPublisher::OnCameraFrame(drivers::CameraFrame&& frame) {
  std::lock_guard<std::mutex> lock(mutex_);
  ApplyThreadOptionsOnce();
  if (frame.camera_index >= num_cameras_) return;  // cameras beyond a stereo pair are not used
  bundles_.clear();
  const uint64_t unmatched_before = synchronizer_.counters().unmatched;
  synchronizer_.Add(std::move(frame), &bundles_);
  stats_->sync_unmatched.fetch_add(synchronizer_.counters().unmatched - unmatched_before,
                                   std::memory_order_relaxed);
  for (const drivers::FrameBundle& bundle : bundles_) PublishBundle(bundle);
}

void SensorPublisher::PublishBundle(const drivers::FrameBundle& bundle) {
  PublishImuBatch();  // the frame's IMU first
  for (const drivers::CameraFrame& f : bundle.frames) {
    const size_t bytes = static_cast<size_t>(f.height) * static_cast<size_t>(f.width);
    if (f.width > kMaxImageWidth || f.height > kMaxImageHeight || bytes > kMaxImageBytes) {
      if (!warned_size_) {
        LONGMAP_LOG_ERROR("camera {}: {}x{} images exceed the topic's {}x{}; frames dropped",
                          f.camera_index, f.width, f.height, kMaxImageWidth, kMaxImageHeight);
        warned_size_ = true;
      }
      return;
    }
  }
  auto loan = frames_.loan();
  const uint64_t sequence = ++frame_sequence_;  // a lost frame still uses its number: VIO sees it
  stats_->frames_in.fetch_add(1, std::memory_order_relaxed);
  if (loan.has_error()) {
    stats_->frames_loan_failed.fetch_add(1, std::memory_order_relaxed);
    if (!warned_loan_) {
      LONGMAP_LOG_ERROR(
          "no shared-memory chunk for a frame (RouDi pool exhausted: use "
          "config/roudi.toml); dropping frames");
      warned_loan_ = true;
    }
    return;
  }
  auto& sample = loan.value();
  sample->sequence = sequence;
  sample->t_ns = bundle.t_ns;
  sample->num_cameras = static_cast<int32_t>(bundle.frames.size());
  for (size_t c = 0; c < bundle.frames.size(); ++c) {
    const drivers::CameraFrame& f = bundle.frames[c];
    CameraImage& image = sample->cameras[c];
    image.width = f.width;
    image.height = f.height;
    image.stride = f.width;  // packed in shared memory
    image.device_sequence = f.sequence;
    for (int y = 0; y < f.height; ++y) {
      std::memcpy(image.pixels + static_cast<size_t>(y) * f.width,
                  f.pixels.data() + static_cast<size_t>(y) * f.stride,
                  static_cast<size_t>(f.width));
    }
  }
  const int64_t now_ns = NowNs();
  sample->published_ns = now_ns;
  sample.publish();
  stats_->last_frame_in_ns.store(now_ns, std::memory_order_relaxed);
}

void SensorPublisher::OnHealthChange(const std::string& stream, drivers::StreamHealth health) {
  LONGMAP_LOG_INFO("sensor stream {}: {}", stream, drivers::StreamHealthName(health));
}

}  // namespace longmap::daemon
