#include "daemon/pose_recorder.h"

#include <chrono>
#include <filesystem>
#include <utility>

#include "shared/core/log.h"
#include "shared/io/trajectory.h"

namespace longmap::daemon {
namespace {

constexpr io::TrajectoryFormat kFormat = io::TrajectoryFormat::kEuroc;

core::Expected<core::AtomicFileWriter> OpenWithHeader(const std::string& path) {
  const core::Expected<int> removed = core::RemoveStaleTemporaries(path);
  if (!removed.ok()) return removed.status().WithContext("record_poses");
  if (*removed > 0) {
    LONGMAP_LOG_INFO("{}: removed {} temporary file(s) of a recorder that died", path, *removed);
  }
  core::Expected<core::AtomicFileWriter> file = core::AtomicFileWriter::Open(path);
  if (!file.ok()) return file.status().WithContext("record_poses");
  LONGMAP_RETURN_IF_ERROR(file->Write(io::FormatTrajectoryHeader(kFormat)));
  return file;
}

}  // namespace

std::string PoseRecorder::OdomPath(const std::string& path) {
  std::filesystem::path p(path);
  const std::string extension = p.extension().string();
  p.replace_extension();
  return p.string() + ".odom" + extension;
}

core::Expected<std::unique_ptr<PoseRecorder>> PoseRecorder::Create(const std::string& path,
                                                                   SourceTimeFn source_time,
                                                                   core::TimeNs time_offset_ns) {
  if (path.empty()) return core::InvalidArgument("record_poses: no file given");
  const std::string odom_path = OdomPath(path);
  LONGMAP_ASSIGN_OR_RETURN(core::AtomicFileWriter map_file, OpenWithHeader(path));
  LONGMAP_ASSIGN_OR_RETURN(core::AtomicFileWriter odom_file, OpenWithHeader(odom_path));
  std::unique_ptr<PoseRecorder> recorder(new PoseRecorder(std::move(map_file), std::move(odom_file),
                                                          std::move(source_time), time_offset_ns));
  recorder->writer_ = std::thread([r = recorder.get()] { r->WriterLoop(); });
  return recorder;
}

PoseRecorder::PoseRecorder(core::AtomicFileWriter map_file, core::AtomicFileWriter odom_file,
                           SourceTimeFn source_time, core::TimeNs time_offset_ns)
    : map_file_(std::move(map_file)),
      odom_file_(std::move(odom_file)),
      source_time_(std::move(source_time)),
      time_offset_ns_(time_offset_ns),
      ring_(kCapacity) {}

PoseRecorder::~PoseRecorder() { StopWriter(); }  // the writers' destructors remove the temporaries

void PoseRecorder::Record(PoseFrame frame, core::TimeNs t_ns, const core::SE3& pose) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (size_ == kCapacity || finished_) {
    ++counters_.dropped;
    return;
  }
  ring_[(head_ + size_) % kCapacity] = Item{frame, t_ns, pose};
  ++size_;
}

void PoseRecorder::WriterLoop() {
  std::vector<Item> batch;
  batch.reserve(kCapacity);
  const auto period = std::chrono::milliseconds(kDrainPeriodMs);
  std::unique_lock<std::mutex> lock(mutex_);
  while (true) {
    // Polled, not notified: Record() stays a copy under a lock.
    stop_requested_.wait_for(lock, period, [this] { return stop_; });
    const bool stop = stop_;
    batch.clear();
    for (; size_ > 0; --size_, head_ = (head_ + 1) % kCapacity) batch.push_back(ring_[head_]);
    lock.unlock();
    WriteBatch(batch);
    lock.lock();
    if (stop && size_ == 0) return;
  }
}

void PoseRecorder::WriteBatch(const std::vector<Item>& batch) {
  if (batch.empty()) return;
  map_text_.clear();
  odom_text_.clear();
  uint64_t map_poses = 0, odom_poses = 0, unmapped = 0;
  for (const Item& item : batch) {
    io::StampedPose pose;
    pose.T_W_B = item.pose;
    pose.t_ns = item.t_ns;
    if (source_time_) {
      const std::optional<core::TimeNs> t = source_time_(item.t_ns - time_offset_ns_);
      if (!t) {
        ++unmapped;
        continue;
      }
      pose.t_ns = *t + time_offset_ns_;
    }
    const bool map = item.frame == PoseFrame::kMap;
    io::AppendTrajectoryLine(pose, kFormat, /*full_euroc=*/false, map ? &map_text_ : &odom_text_);
    ++(map ? map_poses : odom_poses);
  }
  if (write_status_.ok()) {
    write_status_ = map_file_.Write(map_text_);
    if (write_status_.ok()) write_status_ = odom_file_.Write(odom_text_);
    if (!write_status_.ok()) {
      LONGMAP_LOG_ERROR("record_poses: {}; no more poses are recorded", write_status_.ToString());
    }
  }
  std::lock_guard<std::mutex> lock(mutex_);
  counters_.unmapped += unmapped;
  if (write_status_.ok()) {
    counters_.map_poses += map_poses;
    counters_.odom_poses += odom_poses;
  } else {
    counters_.dropped += map_poses + odom_poses;
  }
}

void PoseRecorder::StopWriter() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
    finished_ = true;
  }
  stop_requested_.notify_all();
  if (writer_.joinable()) writer_.join();
}

core::Status PoseRecorder::Finish() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (finished_) return core::FailedPrecondition("record_poses: Finish called twice");
  }
  StopWriter();  // it drains the ring before it returns
  LONGMAP_RETURN_IF_ERROR(write_status_);
  LONGMAP_RETURN_IF_ERROR(map_file_.Commit());
  return odom_file_.Commit();
}

PoseRecorderCounters PoseRecorder::counters() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return counters_;
}

}  // namespace longmap::daemon
