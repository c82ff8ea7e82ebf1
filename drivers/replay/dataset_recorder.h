#pragma once

// The sink of `longmap record`: writes whatever a SensorSource delivers to an ASL dataset folder
// through io::AslDatasetWriter (built in a temporary folder, renamed into place on Finish, so an
// interrupted or failed recording leaves nothing half-written).
//
// Sink calls only queue; a writer thread encodes the PNGs and appends the csv lines, so a camera
// thread is never held up by the disk. A full queue either drops and counts (live sources: a
// device must never stall) or blocks the caller (replay sources at rate 0, which are paced by
// their sink, so nothing is lost). Accelerometer and gyroscope delivered separately (ZR300) are
// merged by drivers::ImuMerger into combined samples at the gyro times. Data that the dataset
// format cannot take is dropped and counted, never written: a stream whose time does not
// increase, an unknown camera, or an image whose size is not the calibrated one.

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <variant>
#include <vector>

#include "drivers/imu_merger.h"
#include "drivers/sensor_source.h"
#include "shared/io/asl_dataset_writer.h"
#include "shared/sensors/rig.h"

namespace longmap::drivers::replay {

enum class QueueFullPolicy {
  kDrop,   // drop the new datum and count it (live devices)
  kBlock,  // wait for the writer (replay sources, paced by their sink)
};

struct RecorderOptions {
  QueueFullPolicy when_full = QueueFullPolicy::kDrop;
  int max_queued_frames = 64;         // camera frames waiting for the writer
  int max_queued_imu = 100000;        // IMU samples waiting for the writer (~8 MB)
  // 0: no limit. Otherwise data stamped later than the first datum + duration_ns is not recorded
  // and duration_reached() turns true.
  core::TimeNs duration_ns = 0;
  ImuMergerOptions imu_merger;
  io::AslDatasetWriterOptions writer;

  core::Status Validate() const;
};

struct RecorderStats {
  uint64_t accepted = 0;              // data queued for writing (frames and IMU samples)
  std::vector<uint64_t> images;       // written, per camera
  uint64_t imu_samples = 0;           // written
  uint64_t dropped_queue_full = 0;    // frames and IMU samples the writer could not keep up with
  uint64_t dropped_out_of_order = 0;  // a stream's time did not increase
  uint64_t dropped_bad_frame = 0;     // unknown camera index, or not the calibrated size
  uint64_t dropped_after_error = 0;   // arrived after a write error (or Finish) stopped it
  uint64_t after_duration = 0;        // beyond duration_ns: not recorded, not a loss
  ImuMergerCounters imu_merger;       // its drops are losses too
  core::TimeNs first_t_ns = 0;        // stamps of the first and the latest datum inside the
  core::TimeNs last_t_ns = 0;         // duration window (0 before any)

  uint64_t total_drops() const;
};

class DatasetRecorder final : public SensorSink {
 public:
  // `root` is the dataset to create (AslDatasetWriter::Create's rules); `rig` is written as its
  // calibration and fixes the cameras and their image sizes.
  static core::Expected<std::unique_ptr<DatasetRecorder>> Create(const std::string& root,
                                                                 const sensors::Rig& rig,
                                                                 const RecorderOptions& options);
  // Without a successful Finish, nothing appears at `root`.
  ~DatasetRecorder() override;

  void OnCameraFrame(CameraFrame&& frame) override;
  void OnImu(const ImuMeasurement& measurement) override;
  void OnHealthChange(const std::string& stream, StreamHealth health) override;

  bool duration_reached() const;
  // The first write error; once set, nothing more is written and Finish returns it.
  core::Status error() const;
  // Writes what is queued, stops the writer thread and commits the dataset. Call once, after the
  // source has stopped.
  core::Status Finish();
  RecorderStats stats() const;

 private:
  struct QueuedImage {
    size_t camera = 0;
    core::TimeNs t_ns = 0;
    CameraFrame frame;
  };
  using Item = std::variant<QueuedImage, sensors::ImuSample>;

  DatasetRecorder(io::AslDatasetWriter writer, const sensors::Rig& rig,
                  const RecorderOptions& options, ImuMerger merger);
  // Under mutex_: the duration window; true if t_ns is inside it.
  bool InsideDuration(core::TimeNs t_ns);
  // Under `lock`: waits for room or counts a drop; false if the datum is dropped.
  bool MakeRoom(std::unique_lock<std::mutex>& lock, bool is_frame);
  void EnqueueImu(std::unique_lock<std::mutex>& lock, const sensors::ImuSample& sample);
  void WriterLoop();

  io::AslDatasetWriter writer_;  // used by the writer thread only (and Finish after the join)
  RecorderOptions options_;
  std::vector<std::pair<int, int>> sizes_;  // calibrated width, height per camera
  std::thread thread_;

  mutable std::mutex mutex_;  // guards everything below
  std::condition_variable changed_;
  std::deque<Item> queue_;
  int queued_frames_ = 0;
  int queued_imu_ = 0;
  bool closing_ = false;
  bool finished_ = false;
  core::Status error_;
  std::optional<core::TimeNs> first_t_ns_;
  bool duration_reached_ = false;
  std::vector<std::optional<core::TimeNs>> last_frame_t_ns_;
  std::optional<core::TimeNs> last_imu_t_ns_;
  ImuMerger merger_;
  RecorderStats stats_;
};

}  // namespace longmap::drivers::replay
