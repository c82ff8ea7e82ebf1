#include "drivers/sim/sim_source.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

namespace longmap::drivers::sim {
namespace {

constexpr size_t kRenderTimeWindow = 5;  // render times kept for the median

double WallSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

core::Status SimSourceOptions::Validate() const {
  if (!(rate >= 0.0 && std::isfinite(rate))) {
    return core::InvalidArgument("sim: rate must be >= 0 (0 = as fast as possible), got " +
                                 std::to_string(rate));
  }
  if (render_ahead_frames < 1) {
    return core::InvalidArgument("sim: render_ahead_frames must be >= 1, got " +
                                 std::to_string(render_ahead_frames));
  }
  if (max_sleep_slice_ns <= 0) return core::InvalidArgument("sim: max_sleep_slice_ns must be > 0");
  if (late_threshold_ns < 0) return core::InvalidArgument("sim: late_threshold_ns must be >= 0");
  return {};
}

SimSource::SimSource(std::unique_ptr<SimFrames> frames, SimSourceOptions options,
                     replay::ReplayClock* clock)
    : frames_(std::move(frames)),
      options_(options),
      clock_(clock != nullptr ? clock : &monotonic_),
      schedule_(options.rate, options.restamp_to_host) {
  LONGMAP_CHECK(frames_ != nullptr, "SimSource needs frames");
  const core::Status valid = options_.Validate();
  LONGMAP_CHECK(valid.ok(), valid.ToString());
  for (const sensors::RigCamera& camera : frames_->rig().cameras) {
    StreamStatus s;
    s.name = camera.label;
    streams_.push_back(std::move(s));
  }
  StreamStatus imu;
  imu.name = frames_->rig().imu.label;
  streams_.push_back(std::move(imu));
  notified_health_.assign(streams_.size(), StreamHealth::kStopped);
}

SimSource::~SimSource() { Stop(); }

core::Status SimSource::Start(SensorSink* sink) {
  if (sink == nullptr) return core::InvalidArgument("sim: Start needs a sink");
  if (started_) {
    return core::FailedPrecondition("sim source " + frames_->Describe() + " was already started");
  }
  started_ = true;
  sink_ = sink;
  SetAllHealth(StreamHealth::kStreaming);
  render_thread_ = std::thread([this] { RenderLoop(); });
  publish_thread_ = std::thread([this] { PublishLoop(); });
  return {};
}

void SimSource::Stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_.store(true, std::memory_order_release);
  }
  changed_.notify_all();
  if (publish_thread_.joinable()) publish_thread_.join();
  if (render_thread_.joinable()) render_thread_.join();
  if (started_ && !finished()) SetAllHealth(StreamHealth::kStopped);
}

std::vector<StreamStatus> SimSource::Status() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return streams_;
}

bool SimSource::WaitUntilFinished(core::TimeNs timeout_ns) const {
  std::unique_lock<std::mutex> lock(mutex_);
  return changed_.wait_for(lock, std::chrono::nanoseconds(timeout_ns),
                           [this] { return finished(); });
}

std::optional<core::TimeNs> SimSource::SessionTimeNs(core::TimeNs stamp_ns) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return schedule_.SourceTimeNs(stamp_ns);
}

std::optional<core::TimeNs> SimSource::StampNs(core::TimeNs session_ns) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return schedule_.StampNs(session_ns);
}

SimTiming SimSource::timing() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return timing_;
}

bool SimSource::ShouldSkip(size_t index) const {
  if (options_.rate <= 0.0 || !schedule_.anchored()) return false;
  if (index < next_frame_) return true;  // the publisher has dropped it already
  const core::TimeNs deadline_ns = schedule_.Deadline(frames_->frame_times()[index]);
  const core::TimeNs now_ns = clock_->NowNs();
  if (now_ns > deadline_ns) return true;
  if (!options_.predict_render_time || recent_render_ns_.empty()) return false;
  std::vector<core::TimeNs> sorted = recent_render_ns_;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  return now_ns + sorted[sorted.size() / 2] > deadline_ns;
}

void SimSource::RenderLoop() {
  const std::vector<core::TimeNs>& times = frames_->frame_times();
  const size_t depth = static_cast<size_t>(options_.render_ahead_frames);
  for (size_t index = 0; index < times.size(); ++index) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      changed_.wait(
          lock, [&] { return stop_.load(std::memory_order_acquire) || rendered_.size() < depth; });
      if (stop_.load(std::memory_order_acquire)) break;
      if (ShouldSkip(index)) {
        ++timing_.frames_not_rendered;
        continue;
      }
    }
    const core::TimeNs start_ns = clock_->NowNs();
    const double start_s = WallSeconds();
    std::vector<cv::Mat> images = frames_->Render(index);
    const double real_s = WallSeconds() - start_s;
    const core::TimeNs render_ns = clock_->NowNs() - start_ns;
    LONGMAP_CHECK(images.size() == streams_.size() - 1,
                  "sim: Render must give one image per camera");
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ++timing_.frames_rendered;
      render_real_s_sum_ += real_s;
      timing_.mean_render_ms =
          1e3 * render_real_s_sum_ / static_cast<double>(timing_.frames_rendered);
      if (recent_render_ns_.size() == kRenderTimeWindow) {
        recent_render_ns_.erase(recent_render_ns_.begin());
      }
      recent_render_ns_.push_back(render_ns);
      // Too late already: the publisher has dropped it.
      if (index >= next_frame_) rendered_.push_back(Rendered{index, std::move(images)});
    }
    changed_.notify_all();
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    render_done_ = true;
  }
  changed_.notify_all();
}

void SimSource::RecordLateness(core::TimeNs deadline_ns, bool imu) {
  const core::TimeNs lateness_ns = std::max<core::TimeNs>(0, clock_->NowNs() - deadline_ns);
  std::lock_guard<std::mutex> lock(mutex_);
  ++timing_.paced;
  lateness_sum_ns_ += static_cast<double>(lateness_ns);
  timing_.mean_lateness_ns = lateness_sum_ns_ / static_cast<double>(timing_.paced);
  timing_.max_lateness_ns = std::max(timing_.max_lateness_ns, lateness_ns);
  if (lateness_ns > options_.late_threshold_ns) {
    ++timing_.late;
    if (imu) ++timing_.imu_late;
  }
}

void SimSource::PublishLoop() {
  const std::vector<sensors::ImuSample>& imu = frames_->imu();
  const std::vector<core::TimeNs>& times = frames_->frame_times();
  const bool paced = options_.rate > 0.0;
  {
    // Anchor the schedule once the first frame exists: the city and the first render are set-up,
    // not lateness.
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [this] {
      return stop_.load(std::memory_order_acquire) || !rendered_.empty() || render_done_;
    });
    if (stop_.load(std::memory_order_acquire)) return;
    constexpr core::TimeNs kNever = std::numeric_limits<core::TimeNs>::max();
    schedule_.Anchor(
        std::min(imu.empty() ? kNever : imu.front().t_ns, times.empty() ? kNever : times.front()),
        clock_->NowNs());
  }
  size_t next_imu = 0;
  while (!stop_.load(std::memory_order_acquire)) {
    size_t frame = 0;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      frame = next_frame_;
    }
    const bool has_imu = next_imu < imu.size();
    const bool has_frame = frame < times.size();
    if (!has_imu && !has_frame) break;
    // At equal times the IMU goes first.
    const bool is_imu = has_imu && (!has_frame || imu[next_imu].t_ns <= times[frame]);
    const core::TimeNs t_ns = is_imu ? imu[next_imu].t_ns : times[frame];
    // The schedule is anchored once, above, before this thread reads it without the lock.
    const core::TimeNs deadline_ns = schedule_.Deadline(t_ns);
    if (paced &&
        !replay::SleepUntilOrStopped(clock_, deadline_ns, options_.max_sleep_slice_ns, stop_)) {
      return;
    }
    const core::TimeNs stamp_ns = options_.restamp_to_host ? deadline_ns : t_ns;
    if (is_imu) {
      if (paced) RecordLateness(deadline_ns, /*imu=*/true);
      DeliverImu(imu[next_imu++], stamp_ns);
      continue;
    }
    std::optional<Rendered> item;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      const auto head_ready = [&] {
        while (!rendered_.empty() && rendered_.front().index < frame) rendered_.pop_front();
        return !rendered_.empty() && rendered_.front().index == frame;
      };
      if (!paced) {
        // Rate 0: the frame is waited for, never dropped.
        changed_.wait(lock, [&] {
          return stop_.load(std::memory_order_acquire) || head_ready() || render_done_;
        });
        if (stop_.load(std::memory_order_acquire)) return;
      }
      if (head_ready()) {
        item = std::move(rendered_.front());
        rendered_.pop_front();
      } else {
        DropFrame(frame);
      }
      ++next_frame_;
    }
    changed_.notify_all();  // room for the renderer
    NotifyHealthChanges();
    if (item) {
      if (paced) RecordLateness(deadline_ns, /*imu=*/false);
      DeliverFrame(*item, stamp_ns);
      NotifyHealthChanges();
    }
  }
  if (!stop_.load(std::memory_order_acquire)) Finish();
}

void SimSource::DropFrame(size_t index) {
  ++timing_.frames_not_ready;
  const std::string why = frames_->Describe() + ": frame " + std::to_string(index) + " at " +
                          std::to_string(frames_->frame_times()[index]) +
                          " ns was not rendered by its deadline (the renderer is behind)";
  for (size_t c = 0; c + 1 < streams_.size(); ++c) {
    StreamStatus& stream = streams_[c];
    ++stream.counters.drops;
    if (!last_frame_dropped_) ++stream.counters.sequence_gaps;
    stream.health = StreamHealth::kDegraded;
    stream.last_error = why;
  }
  last_frame_dropped_ = true;
}

void SimSource::DeliverImu(const sensors::ImuSample& sample, core::TimeNs stamp_ns) {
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

void SimSource::DeliverFrame(const Rendered& rendered, core::TimeNs stamp_ns) {
  for (size_t c = 0; c < rendered.images.size(); ++c) {
    const cv::Mat& gray = rendered.images[c];
    LONGMAP_CHECK(gray.type() == CV_8UC1, "sim: Render must give 8-bit grey images");
    CameraFrame frame;
    frame.camera_index = static_cast<int>(c);
    frame.t_ns = stamp_ns;
    frame.sequence = rendered.index;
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
  std::lock_guard<std::mutex> lock(mutex_);
  last_frame_dropped_ = false;
  for (size_t c = 0; c < rendered.images.size(); ++c) {
    ++streams_[c].counters.frames;
    streams_[c].health = StreamHealth::kStreaming;
  }
}

void SimSource::NotifyHealthChanges() {
  std::vector<HealthChange> changes;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    changes = TakeHealthChanges(streams_, &notified_health_);
  }
  for (const HealthChange& change : changes) sink_->OnHealthChange(change.stream, change.health);
}

void SimSource::SetAllHealth(StreamHealth health) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (StreamStatus& stream : streams_) stream.health = health;
  }
  NotifyHealthChanges();
}

void SimSource::Finish() {
  SetAllHealth(StreamHealth::kStopped);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    finished_.store(true, std::memory_order_release);
  }
  changed_.notify_all();
}

}  // namespace longmap::drivers::sim
