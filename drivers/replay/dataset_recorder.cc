#include "drivers/replay/dataset_recorder.h"

#include <algorithm>
#include <utility>

#include <opencv2/core.hpp>

#include "shared/core/log.h"

namespace longmap::drivers::replay {

core::Status RecorderOptions::Validate() const {
  if (max_queued_frames < 1) {
    return core::InvalidArgument("recorder: max_queued_frames must be >= 1, got " +
                                 std::to_string(max_queued_frames));
  }
  if (max_queued_imu < 1) {
    return core::InvalidArgument("recorder: max_queued_imu must be >= 1, got " +
                                 std::to_string(max_queued_imu));
  }
  if (duration_ns < 0) return core::InvalidArgument("recorder: duration_ns must be >= 0");
  LONGMAP_RETURN_IF_ERROR(imu_merger.Validate());
  return writer.Validate();
}

uint64_t RecorderStats::total_drops() const {
  return dropped_queue_full + dropped_out_of_order + dropped_bad_frame + dropped_after_error +
         imu_merger.dropped_before_accel + imu_merger.dropped_accel_gap +
         imu_merger.dropped_out_of_order + imu_merger.dropped_overflow + imu_merger.dropped_empty;
}

core::Expected<std::unique_ptr<DatasetRecorder>> DatasetRecorder::Create(
    const std::string& root, const sensors::Rig& rig, const RecorderOptions& options) {
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  LONGMAP_ASSIGN_OR_RETURN(ImuMerger merger, ImuMerger::Create(options.imu_merger));
  LONGMAP_ASSIGN_OR_RETURN(io::AslDatasetWriter writer,
                           io::AslDatasetWriter::Create(root, rig, options.writer));
  return std::unique_ptr<DatasetRecorder>(
      new DatasetRecorder(std::move(writer), rig, options, std::move(merger)));
}

DatasetRecorder::DatasetRecorder(io::AslDatasetWriter writer, const sensors::Rig& rig,
                                 const RecorderOptions& options, ImuMerger merger)
    : writer_(std::move(writer)), options_(options), merger_(std::move(merger)) {
  for (const sensors::RigCamera& camera : rig.cameras) {
    sizes_.emplace_back(camera.camera.width(), camera.camera.height());
  }
  last_frame_t_ns_.resize(rig.cameras.size());
  stats_.images.assign(rig.cameras.size(), 0);
  thread_ = std::thread([this] { WriterLoop(); });
}

DatasetRecorder::~DatasetRecorder() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    closing_ = true;
  }
  changed_.notify_all();
  if (thread_.joinable()) thread_.join();
}

bool DatasetRecorder::InsideDuration(core::TimeNs t_ns) {
  if (!first_t_ns_.has_value()) {
    first_t_ns_ = t_ns;
    stats_.first_t_ns = stats_.last_t_ns = t_ns;
  }
  if (options_.duration_ns > 0 && t_ns - *first_t_ns_ > options_.duration_ns) {
    duration_reached_ = true;
    ++stats_.after_duration;
    return false;
  }
  stats_.last_t_ns = std::max(stats_.last_t_ns, t_ns);
  return true;
}

bool DatasetRecorder::MakeRoom(std::unique_lock<std::mutex>& lock, bool is_frame) {
  auto full = [&] {
    return is_frame ? queued_frames_ >= options_.max_queued_frames
                    : queued_imu_ >= options_.max_queued_imu;
  };
  if (options_.when_full == QueueFullPolicy::kBlock) {
    changed_.wait(lock, [&] { return !full() || closing_ || !error_.ok(); });
  }
  if (!error_.ok() || closing_) {
    ++stats_.dropped_after_error;
    return false;
  }
  if (full()) {
    ++stats_.dropped_queue_full;
    return false;
  }
  return true;
}

void DatasetRecorder::OnCameraFrame(CameraFrame&& frame) {
  std::unique_lock<std::mutex> lock(mutex_);
  const int c = frame.camera_index;
  if (c < 0 || static_cast<size_t>(c) >= sizes_.size() || frame.width != sizes_[c].first ||
      frame.height != sizes_[c].second || frame.stride < frame.width ||
      frame.pixels.size() < static_cast<size_t>(frame.stride) * frame.height) {
    ++stats_.dropped_bad_frame;
    return;
  }
  if (!InsideDuration(frame.t_ns)) return;
  std::optional<core::TimeNs>& last = last_frame_t_ns_[c];
  if (last.has_value() && frame.t_ns <= *last) {
    ++stats_.dropped_out_of_order;
    return;
  }
  if (!MakeRoom(lock, /*is_frame=*/true)) return;
  last = frame.t_ns;
  const core::TimeNs t_ns = frame.t_ns;
  queue_.emplace_back(QueuedImage{static_cast<size_t>(c), t_ns, std::move(frame)});
  ++queued_frames_;
  ++stats_.accepted;
  lock.unlock();
  changed_.notify_all();
}

void DatasetRecorder::EnqueueImu(std::unique_lock<std::mutex>& lock,
                                 const sensors::ImuSample& sample) {
  if (!InsideDuration(sample.t_ns)) return;
  if (last_imu_t_ns_.has_value() && sample.t_ns <= *last_imu_t_ns_) {
    ++stats_.dropped_out_of_order;
    return;
  }
  if (!MakeRoom(lock, /*is_frame=*/false)) return;
  last_imu_t_ns_ = sample.t_ns;
  queue_.emplace_back(sample);
  ++queued_imu_;
  ++stats_.accepted;
}

void DatasetRecorder::OnImu(const ImuMeasurement& measurement) {
  std::unique_lock<std::mutex> lock(mutex_);
  std::vector<sensors::ImuSample> samples;
  merger_.Add(measurement, &samples);
  stats_.imu_merger = merger_.counters();
  for (const sensors::ImuSample& sample : samples) EnqueueImu(lock, sample);
  lock.unlock();
  changed_.notify_all();
}

void DatasetRecorder::OnHealthChange(const std::string& stream, StreamHealth health) {
  LONGMAP_LOG_INFO("record: {} is {}", stream, StreamHealthName(health));
}

void DatasetRecorder::WriterLoop() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (true) {
    changed_.wait(lock, [this] { return !queue_.empty() || closing_; });
    if (queue_.empty()) return;  // closing and drained
    Item item = std::move(queue_.front());
    queue_.pop_front();
    const bool is_frame = std::holds_alternative<QueuedImage>(item);
    if (is_frame) {
      --queued_frames_;
    } else {
      --queued_imu_;
    }
    const bool failed = !error_.ok();
    lock.unlock();
    changed_.notify_all();  // room for a blocked sink
    core::Status status;
    if (!failed) {
      if (is_frame) {
        QueuedImage& image = std::get<QueuedImage>(item);
        // A view of the frame's pixels: the writer encodes it before `item` goes away.
        const cv::Mat view(image.frame.height, image.frame.width, CV_8UC1,
                           image.frame.pixels.data(), static_cast<size_t>(image.frame.stride));
        status = writer_.AddImage(image.camera, image.t_ns, view);
      } else {
        status = writer_.AddImu(std::get<sensors::ImuSample>(item));
      }
    }
    lock.lock();
    if (failed) {
      ++stats_.dropped_after_error;
    } else if (!status.ok()) {
      error_ = status;
      ++stats_.dropped_after_error;
      changed_.notify_all();
    } else if (is_frame) {
      ++stats_.images[std::get<QueuedImage>(item).camera];
    } else {
      ++stats_.imu_samples;
    }
  }
}

bool DatasetRecorder::duration_reached() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return duration_reached_;
}

core::Status DatasetRecorder::error() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return error_;
}

core::Status DatasetRecorder::Finish() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (finished_) return core::FailedPrecondition("recorder: Finish() called twice");
    finished_ = true;
    closing_ = true;
  }
  changed_.notify_all();
  if (thread_.joinable()) thread_.join();
  const core::Status status = error();
  if (!status.ok()) return status;
  return writer_.Finish();
}

RecorderStats DatasetRecorder::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stats_;
}

}  // namespace longmap::drivers::replay
