#include "drivers/replay/replay_source.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <utility>

namespace longmap::drivers::replay {

core::Status ReplayOptions::Validate() const {
  if (!(rate >= 0.0 && std::isfinite(rate))) {
    return core::InvalidArgument("replay: rate must be >= 0 (0 = as fast as possible), got " +
                                 std::to_string(rate));
  }
  if (prefetch_frames < 1) {
    return core::InvalidArgument("replay: prefetch_frames must be >= 1, got " +
                                 std::to_string(prefetch_frames));
  }
  if (max_sleep_slice_ns <= 0) {
    return core::InvalidArgument("replay: max_sleep_slice_ns must be > 0");
  }
  if (late_threshold_ns < 0) {
    return core::InvalidArgument("replay: late_threshold_ns must be >= 0");
  }
  return {};
}

ReplaySource::ReplaySource(std::unique_ptr<ReplayData> data, ReplayOptions options,
                           ReplayClock* clock)
    : data_(std::move(data)),
      options_(options),
      clock_(clock != nullptr ? clock : &monotonic_),
      schedule_(options.rate, options.restamp_to_host) {
  LONGMAP_CHECK(data_ != nullptr, "ReplaySource needs data");
  const core::Status valid = options_.Validate();
  LONGMAP_CHECK(valid.ok(), valid.ToString());
  const size_t n = data_->num_cameras();
  LONGMAP_CHECK(n == data_->rig().cameras.size(), "replay data and rig disagree on the cameras");
  loaded_.resize(n);
  next_load_.assign(n, 0);
  next_deliver_.assign(n, 0);
  last_t_ns_.assign(n, 0);
  for (size_t c = 0; c < n; ++c) {
    StreamStatus s;
    s.name = data_->rig().cameras[c].label;
    streams_.push_back(std::move(s));
  }
  StreamStatus imu;
  imu.name = data_->rig().imu.label;
  streams_.push_back(std::move(imu));
  notified_health_.assign(streams_.size(), StreamHealth::kStopped);
}

ReplaySource::~ReplaySource() { Stop(); }

core::Status ReplaySource::Start(SensorSink* sink) {
  if (sink == nullptr) return core::InvalidArgument("replay: Start needs a sink");
  if (started_) {
    return core::FailedPrecondition("replay of " + data_->Describe() + " was already started");
  }
  started_ = true;
  sink_ = sink;
  SetAllHealth(StreamHealth::kStreaming);
  prefetch_thread_ = std::thread([this] { PrefetchLoop(); });
  publish_thread_ = std::thread([this] { PublishLoop(); });
  return {};
}

void ReplaySource::Stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_.store(true, std::memory_order_release);
  }
  changed_.notify_all();
  if (publish_thread_.joinable()) publish_thread_.join();
  if (prefetch_thread_.joinable()) prefetch_thread_.join();
  if (started_ && !finished()) SetAllHealth(StreamHealth::kStopped);
}

std::vector<StreamStatus> ReplaySource::Status() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return streams_;
}

bool ReplaySource::WaitUntilFinished(core::TimeNs timeout_ns) const {
  std::unique_lock<std::mutex> lock(mutex_);
  return changed_.wait_for(lock, std::chrono::nanoseconds(timeout_ns),
                           [this] { return finished(); });
}

std::optional<core::TimeNs> ReplaySource::RecordingTimeNs(core::TimeNs stamp_ns) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return schedule_.SourceTimeNs(stamp_ns);
}

std::optional<core::TimeNs> ReplaySource::StampNs(core::TimeNs recording_ns) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return schedule_.StampNs(recording_ns);
}

ReplayTiming ReplaySource::timing() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return timing_;
}

void ReplaySource::PrefetchLoop() {
  const size_t n = loaded_.size();
  const size_t depth = static_cast<size_t>(options_.prefetch_frames);
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stop_.load(std::memory_order_acquire)) {
    // The camera with the fewest images ready, so equal-rate cameras load in step.
    size_t best = n;
    bool more = false;
    for (size_t c = 0; c < n; ++c) {
      if (next_load_[c] >= data_->num_frames(c)) continue;
      more = true;
      if (loaded_[c].size() < depth && (best == n || loaded_[c].size() < loaded_[best].size())) {
        best = c;
      }
    }
    if (!more) return;
    if (best == n) {
      changed_.wait(lock);
      continue;
    }
    const size_t index = next_load_[best]++;
    lock.unlock();
    core::Expected<ReplayImage> image = data_->LoadFrame(best, index);
    lock.lock();
    loaded_[best].push_back(Loaded{index, std::move(image)});
    changed_.notify_all();
  }
}

ReplaySource::Pick ReplaySource::ChooseNext(size_t* camera) {
  const std::vector<sensors::ImuSample>& imu = data_->imu();
  core::TimeNs best_t = 0;
  Pick pick = Pick::kNone;
  if (next_imu_ < imu.size()) {
    best_t = imu[next_imu_].t_ns;
    pick = Pick::kImu;
  }
  for (size_t c = 0; c < loaded_.size(); ++c) {
    // Unusable heads first: failed loads and frames not after the camera's previous one.
    while (!loaded_[c].empty()) {
      Loaded& head = loaded_[c].front();
      StreamStatus& stream = streams_[c];
      if (!head.image.ok()) {
        ++stream.counters.drops;
        ++stream.counters.errors;
        stream.last_error = head.image.status().ToString();
        stream.health = StreamHealth::kDegraded;
      } else if (next_deliver_[c] > 0 && head.image->t_ns <= last_t_ns_[c]) {
        ++stream.counters.drops;
        stream.last_error = data_->Describe() + ": " + stream.name + " frame " +
                            std::to_string(head.index) + " at " +
                            std::to_string(head.image->t_ns) + " ns is not after the previous one";
        stream.health = StreamHealth::kDegraded;
      } else {
        break;
      }
      loaded_[c].pop_front();
      ++next_deliver_[c];
      changed_.notify_all();
    }
    if (next_deliver_[c] >= data_->num_frames(c)) continue;  // this camera is done
    if (loaded_[c].empty()) return Pick::kWait;               // its next image is still loading
    const core::TimeNs t = loaded_[c].front().image->t_ns;
    // Strictly earlier wins, so at equal times the IMU and lower camera indices go first.
    if (pick == Pick::kNone || t < best_t) {
      best_t = t;
      pick = Pick::kCamera;
      *camera = c;
    }
  }
  return pick;
}

void ReplaySource::PublishLoop() {
  const std::vector<sensors::ImuSample>& imu = data_->imu();
  const bool paced = options_.rate > 0.0;
  while (!stop_.load(std::memory_order_acquire)) {
    size_t camera = 0;
    core::TimeNs t_ns = 0;
    core::TimeNs deadline_ns = 0;
    Pick pick;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      bool stalled = false;
      while ((pick = ChooseNext(&camera)) == Pick::kWait) {
        if (!stalled) ++timing_.prefetch_stalls;
        stalled = true;
        changed_.wait(lock);
        if (stop_.load(std::memory_order_acquire)) return;
      }
      if (pick == Pick::kNone) break;
      t_ns = pick == Pick::kImu ? imu[next_imu_].t_ns : loaded_[camera].front().image->t_ns;
      if (!schedule_.anchored()) schedule_.Anchor(t_ns, clock_->NowNs());
      deadline_ns = schedule_.Deadline(t_ns);
    }
    NotifyHealthChanges();
    if (paced) {
      if (!SleepUntilOrStopped(clock_, deadline_ns, options_.max_sleep_slice_ns, stop_)) return;
      const core::TimeNs lateness_ns = std::max<core::TimeNs>(0, clock_->NowNs() - deadline_ns);
      std::lock_guard<std::mutex> lock(mutex_);
      ++timing_.paced;
      lateness_sum_ns_ += static_cast<double>(lateness_ns);
      timing_.mean_lateness_ns = lateness_sum_ns_ / static_cast<double>(timing_.paced);
      timing_.max_lateness_ns = std::max(timing_.max_lateness_ns, lateness_ns);
      if (lateness_ns > options_.late_threshold_ns) ++timing_.late;
    }
    const core::TimeNs stamp_ns = options_.restamp_to_host ? deadline_ns : t_ns;
    if (pick == Pick::kImu) {
      Deliver(imu[next_imu_], stamp_ns);
      continue;
    }
    Loaded item;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      item = std::move(loaded_[camera].front());
      loaded_[camera].pop_front();
    }
    changed_.notify_all();  // room for the prefetcher
    Deliver(camera, item.index, t_ns, item.image->gray, stamp_ns);
  }
  if (!stop_.load(std::memory_order_acquire)) Finish();
}

void ReplaySource::Deliver(const sensors::ImuSample& sample, core::TimeNs stamp_ns) {
  ImuMeasurement m;
  m.t_ns = stamp_ns;
  m.has_accel = true;
  m.has_gyro = true;
  m.accel_mps2 = sample.accel_mps2;
  m.gyro_radps = sample.gyro_radps;
  sink_->OnImu(m);
  std::lock_guard<std::mutex> lock(mutex_);
  ++next_imu_;
  ++streams_.back().counters.frames;
}

void ReplaySource::Deliver(size_t camera, size_t index, core::TimeNs t_ns, const cv::Mat& gray,
                           core::TimeNs stamp_ns) {
  CameraFrame frame;
  frame.camera_index = static_cast<int>(camera);
  frame.t_ns = stamp_ns;
  frame.sequence = index;
  frame.width = gray.cols;
  frame.height = gray.rows;
  frame.stride = gray.cols;
  frame.pixels.resize(static_cast<size_t>(gray.cols) * gray.rows);
  for (int y = 0; y < gray.rows; ++y) {
    std::copy(gray.ptr<uint8_t>(y), gray.ptr<uint8_t>(y) + gray.cols,
              frame.pixels.data() + static_cast<size_t>(y) * gray.cols);
  }
  sink_->OnCameraFrame(std::move(frame));
  std::lock_guard<std::mutex> lock(mutex_);
  ++next_deliver_[camera];
  last_t_ns_[camera] = t_ns;
  ++streams_[camera].counters.frames;
  streams_[camera].health = StreamHealth::kStreaming;
}

void ReplaySource::NotifyHealthChanges() {
  std::vector<HealthChange> changes;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    changes = TakeHealthChanges(streams_, &notified_health_);
  }
  for (const HealthChange& change : changes) sink_->OnHealthChange(change.stream, change.health);
}

void ReplaySource::SetAllHealth(StreamHealth health) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (StreamStatus& stream : streams_) stream.health = health;
  }
  NotifyHealthChanges();
}

void ReplaySource::Finish() {
  SetAllHealth(StreamHealth::kStopped);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    finished_.store(true, std::memory_order_release);
  }
  changed_.notify_all();
}

}  // namespace longmap::drivers::replay
