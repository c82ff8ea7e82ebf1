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

replay::PlaybackPacing Pacing(const SimSourceOptions& o) {
  return {o.rate, o.restamp_to_host, o.max_sleep_slice_ns, o.late_threshold_ns};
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

core::Expected<std::unique_ptr<SimSource>> SimSource::Create(std::unique_ptr<SimFrames> frames,
                                                             SimSourceOptions options,
                                                             replay::ReplayClock* clock) {
  LONGMAP_CHECK(frames != nullptr, "SimSource needs frames");
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  return std::unique_ptr<SimSource>(new SimSource(std::move(frames), options, clock));
}

SimSource::SimSource(std::unique_ptr<SimFrames> frames, SimSourceOptions options,
                     replay::ReplayClock* clock)
    : PlaybackSource(frames->rig(), "sim", Pacing(options), clock),
      frames_(std::move(frames)),
      options_(options) {}

SimSource::~SimSource() { Stop(); }

SimTiming SimSource::timing() const {
  std::lock_guard<std::mutex> lock(mutex_);
  SimTiming timing = timing_;
  static_cast<replay::DeliveryTiming&>(timing) = delivery_;
  return timing;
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

void SimSource::ProduceLoop() {
  const std::vector<core::TimeNs>& times = frames_->frame_times();
  const size_t depth = static_cast<size_t>(options_.render_ahead_frames);
  for (size_t index = 0; index < times.size(); ++index) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      changed_.wait(
          lock, [&] { return stopping() || rendered_.size() < depth; });
      if (stopping()) break;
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

void SimSource::PublishLoop() {
  const std::vector<sensors::ImuSample>& imu = frames_->imu();
  const std::vector<core::TimeNs>& times = frames_->frame_times();
  {
    // Anchor the schedule once the first frame exists: the city and the first render are set-up,
    // not lateness.
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [this] {
      return stopping() || !rendered_.empty() || render_done_;
    });
    if (stopping()) return;
    constexpr core::TimeNs kNever = std::numeric_limits<core::TimeNs>::max();
    schedule_.Anchor(
        std::min(imu.empty() ? kNever : imu.front().t_ns, times.empty() ? kNever : times.front()),
        clock_->NowNs());
  }
  size_t next_imu = 0;
  while (!stopping()) {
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
    if (paced() && !SleepUntil(deadline_ns)) return;
    const core::TimeNs stamp_ns = Stamp(deadline_ns, t_ns);
    if (is_imu) {
      if (paced() && RecordLateness(deadline_ns)) {
        std::lock_guard<std::mutex> lock(mutex_);
        ++timing_.imu_late;
      }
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
      if (!paced()) {
        // Rate 0: the frame is waited for, never dropped.
        changed_.wait(lock, [&] {
          return stopping() || head_ready() || render_done_;
        });
        if (stopping()) return;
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
      if (paced()) RecordLateness(deadline_ns);
      DeliverFrame(*item, stamp_ns);
      NotifyHealthChanges();
    }
  }
  if (!stopping()) Finish();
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

void SimSource::DeliverFrame(const Rendered& rendered, core::TimeNs stamp_ns) {
  for (size_t c = 0; c < rendered.images.size(); ++c) {
    DeliverImage(c, rendered.index, rendered.images[c], stamp_ns);
  }
  std::lock_guard<std::mutex> lock(mutex_);
  last_frame_dropped_ = false;
  for (size_t c = 0; c < rendered.images.size(); ++c) {
    ++streams_[c].counters.frames;
    streams_[c].health = StreamHealth::kStreaming;
  }
}

}  // namespace longmap::drivers::sim
