#include "drivers/replay/playback_source.h"

#include <algorithm>
#include <chrono>
#include <utility>

namespace longmap::drivers::replay {

PlaybackSource::PlaybackSource(const sensors::Rig& rig, std::string kind, const PlaybackPacing& pacing,
                               ReplayClock* clock)
    : clock_(clock != nullptr ? clock : &monotonic_),
      schedule_(pacing.rate, pacing.restamp_to_host),
      kind_(std::move(kind)),
      pacing_(pacing) {
  for (const sensors::RigCamera& camera : rig.cameras) {
    StreamStatus s;
    s.name = camera.label;
    streams_.push_back(std::move(s));
  }
  StreamStatus imu;
  imu.name = rig.imu.label;
  streams_.push_back(std::move(imu));
  notified_health_.assign(streams_.size(), StreamHealth::kStopped);
}

PlaybackSource::~PlaybackSource() {
  LONGMAP_CHECK(!produce_thread_.joinable() && !publish_thread_.joinable(),
                kind_ + ": the derived source's destructor must call Stop()");
}

core::Status PlaybackSource::Start(SensorSink* sink) {
  if (sink == nullptr) return core::InvalidArgument(kind_ + ": Start needs a sink");
  if (started_) return core::FailedPrecondition(kind_ + " of " + Describe() + " was already started");
  started_ = true;
  sink_ = sink;
  SetAllHealth(StreamHealth::kStreaming);
  produce_thread_ = std::thread([this] { ProduceLoop(); });
  publish_thread_ = std::thread([this] { PublishLoop(); });
  return {};
}

void PlaybackSource::Stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_.store(true, std::memory_order_release);
  }
  changed_.notify_all();
  if (publish_thread_.joinable()) publish_thread_.join();
  if (produce_thread_.joinable()) produce_thread_.join();
  if (started_ && !finished()) SetAllHealth(StreamHealth::kStopped);
}

std::vector<StreamStatus> PlaybackSource::Status() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return streams_;
}

bool PlaybackSource::WaitUntilFinished(core::TimeNs timeout_ns) const {
  std::unique_lock<std::mutex> lock(mutex_);
  return changed_.wait_for(lock, std::chrono::nanoseconds(timeout_ns), [this] { return finished(); });
}

bool PlaybackSource::SleepUntil(core::TimeNs deadline_ns) const {
  return SleepUntilOrStopped(clock_, deadline_ns, pacing_.max_sleep_slice_ns, stop_);
}

bool PlaybackSource::RecordLateness(core::TimeNs deadline_ns) {
  const core::TimeNs lateness_ns = std::max<core::TimeNs>(0, clock_->NowNs() - deadline_ns);
  std::lock_guard<std::mutex> lock(mutex_);
  ++delivery_.paced;
  lateness_sum_ns_ += static_cast<double>(lateness_ns);
  delivery_.mean_lateness_ns = lateness_sum_ns_ / static_cast<double>(delivery_.paced);
  delivery_.max_lateness_ns = std::max(delivery_.max_lateness_ns, lateness_ns);
  const bool late = lateness_ns > pacing_.late_threshold_ns;
  if (late) ++delivery_.late;
  return late;
}

void PlaybackSource::DeliverImu(const sensors::ImuSample& sample, core::TimeNs stamp_ns) {
  ImuMeasurement m;
  m.t_ns = stamp_ns;
  m.has_accel = true;
  m.has_gyro = true;
  m.accel_mps2 = sample.accel_mps2;
  m.gyro_radps = sample.gyro_radps;
  sink_->OnImu(m);
  std::lock_guard<std::mutex> lock(mutex_);
  ++streams_.back().counters.frames;
}

void PlaybackSource::DeliverImage(size_t camera, uint64_t sequence, const cv::Mat& gray,
                                  core::TimeNs stamp_ns) {
  LONGMAP_CHECK(gray.type() == CV_8UC1, kind_ + ": camera images must be 8-bit grey");
  CameraFrame frame;
  frame.camera_index = static_cast<int>(camera);
  frame.t_ns = stamp_ns;
  frame.sequence = sequence;
  frame.width = gray.cols;
  frame.height = gray.rows;
  frame.stride = gray.cols;
  frame.pixels.resize(static_cast<size_t>(gray.cols) * gray.rows);
  for (int y = 0; y < gray.rows; ++y) {
    std::copy(gray.ptr<uint8_t>(y), gray.ptr<uint8_t>(y) + gray.cols,
              frame.pixels.data() + static_cast<size_t>(y) * gray.cols);
  }
  sink_->OnCameraFrame(std::move(frame));
}

void PlaybackSource::NotifyHealthChanges() {
  std::vector<HealthChange> changes;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    changes = TakeHealthChanges(streams_, &notified_health_);
  }
  for (const HealthChange& change : changes) sink_->OnHealthChange(change.stream, change.health);
}

void PlaybackSource::SetAllHealth(StreamHealth health) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (StreamStatus& stream : streams_) stream.health = health;
  }
  NotifyHealthChanges();
}

void PlaybackSource::Finish() {
  SetAllHealth(StreamHealth::kStopped);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    finished_.store(true, std::memory_order_release);
  }
  changed_.notify_all();
}

std::optional<core::TimeNs> PlaybackSource::SourceTimeNs(core::TimeNs stamp_ns) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return schedule_.SourceTimeNs(stamp_ns);
}

std::optional<core::TimeNs> PlaybackSource::StampNs(core::TimeNs source_ns) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return schedule_.StampNs(source_ns);
}

}  // namespace longmap::drivers::replay
