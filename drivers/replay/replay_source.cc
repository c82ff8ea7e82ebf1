#include "drivers/replay/replay_source.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <utility>

namespace longmap::drivers::replay {
namespace {

PlaybackPacing Pacing(const ReplayOptions& o) {
  return {o.rate, o.restamp_to_host, o.max_sleep_slice_ns, o.late_threshold_ns};
}

}  // namespace

core::Status ReplayOptions::Validate() const {
  if (!(rate >= 0.0 && std::isfinite(rate))) {
    return core::InvalidArgument("replay: rate must be >= 0 (0 = as fast as possible), got " +
                                 std::to_string(rate));
  }
  if (loops < 1) {
    return core::InvalidArgument("replay: loops must be >= 1 (1 = play once), got " +
                                 std::to_string(loops));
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

core::Expected<std::unique_ptr<ReplaySource>> ReplaySource::Create(
    std::unique_ptr<ReplayData> data, ReplayOptions options, ReplayClock* clock) {
  LONGMAP_CHECK(data != nullptr, "ReplaySource needs data");
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  return std::unique_ptr<ReplaySource>(new ReplaySource(std::move(data), options, clock));
}

ReplaySource::ReplaySource(std::unique_ptr<ReplayData> data, ReplayOptions options,
                           ReplayClock* clock)
    : PlaybackSource(data->rig(), "replay", Pacing(options), clock),
      data_(std::move(data)),
      options_(options) {
  const size_t n = data_->num_cameras();
  LONGMAP_CHECK(n == data_->rig().cameras.size(), "replay data and rig disagree on the cameras");
  const std::vector<sensors::ImuSample>& imu = data_->imu();
  if (options_.loops > 1 && imu.size() >= 2) {
    // One camera frame period after the end: to the estimator the seam is a frame like any other
    // (whose motion makes no sense), not a frame a few ms after the last one.
    const core::TimeNs span_ns = imu.back().t_ns - imu.front().t_ns;
    const double rate_hz = data_->rig().cameras.empty() ? 0.0 : data_->rig().cameras[0].rate_hz;
    loops_ = static_cast<size_t>(options_.loops);
    const core::TimeNs frame_period_ns =
        rate_hz > 0.0 ? static_cast<core::TimeNs>(std::llround(1e9 / rate_hz))
                      : span_ns / static_cast<core::TimeNs>(imu.size() - 1);
    loop_period_ns_ = span_ns + frame_period_ns;
  }
  loaded_.resize(n);
  next_load_.assign(n, 0);
  next_deliver_.assign(n, 0);
  last_t_ns_.assign(n, 0);
}

ReplaySource::~ReplaySource() { Stop(); }

int ReplaySource::loops_started() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return loops_started_;
}

sensors::ImuSample ReplaySource::LoopedImuSample(size_t index) const {
  const std::vector<sensors::ImuSample>& imu = data_->imu();
  sensors::ImuSample sample = imu[index % imu.size()];
  sample.t_ns += LoopShift(index, imu.size());
  return sample;
}

ReplayTiming ReplaySource::timing() const {
  std::lock_guard<std::mutex> lock(mutex_);
  ReplayTiming timing;
  static_cast<DeliveryTiming&>(timing) = delivery_;
  timing.prefetch_stalls = prefetch_stalls_;
  return timing;
}

void ReplaySource::ProduceLoop() {
  const size_t n = loaded_.size();
  const size_t depth = static_cast<size_t>(options_.prefetch_frames);
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stopping()) {
    // The camera with the fewest images ready, so equal-rate cameras load in step.
    size_t best = n;
    bool more = false;
    for (size_t c = 0; c < n; ++c) {
      if (next_load_[c] >= LoopedFrames(c)) continue;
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
    const size_t per_loop = data_->num_frames(best);
    lock.unlock();
    core::Expected<ReplayImage> image = data_->LoadFrame(best, index % per_loop);
    if (image.ok()) image->t_ns += LoopShift(index, per_loop);
    lock.lock();
    loaded_[best].push_back(Loaded{index, std::move(image)});
    changed_.notify_all();
  }
}

ReplaySource::Pick ReplaySource::ChooseNext(size_t* camera) {
  core::TimeNs best_t = 0;
  Pick pick = Pick::kNone;
  if (next_imu_ < LoopedImu()) {
    best_t = LoopedImuSample(next_imu_).t_ns;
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
    if (next_deliver_[c] >= LoopedFrames(c)) continue;  // this camera is done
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
  while (!stopping()) {
    size_t camera = 0;
    core::TimeNs t_ns = 0;
    core::TimeNs deadline_ns = 0;
    Pick pick;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      bool stalled = false;
      while ((pick = ChooseNext(&camera)) == Pick::kWait) {
        if (!stalled) ++prefetch_stalls_;
        stalled = true;
        changed_.wait(lock);
        if (stopping()) return;
      }
      if (pick == Pick::kNone) break;
      const size_t loop = pick == Pick::kImu
                              ? next_imu_ / data_->imu().size()
                              : loaded_[camera].front().index / data_->num_frames(camera);
      loops_started_ = std::max(loops_started_, static_cast<int>(loop) + 1);
      t_ns = pick == Pick::kImu ? LoopedImuSample(next_imu_).t_ns
                                : loaded_[camera].front().image->t_ns;
      if (!schedule_.anchored()) schedule_.Anchor(t_ns, clock_->NowNs());
      deadline_ns = schedule_.Deadline(t_ns);
    }
    NotifyHealthChanges();
    if (paced()) {
      if (!SleepUntil(deadline_ns)) return;
      RecordLateness(deadline_ns);
    }
    const core::TimeNs stamp_ns = Stamp(deadline_ns, t_ns);
    if (pick == Pick::kImu) {
      DeliverImu(LoopedImuSample(next_imu_), stamp_ns);
      std::lock_guard<std::mutex> lock(mutex_);
      ++next_imu_;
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
  if (!stopping()) Finish();
}

void ReplaySource::Deliver(size_t camera, size_t index, core::TimeNs t_ns, const cv::Mat& gray,
                           core::TimeNs stamp_ns) {
  DeliverImage(camera, index, gray, stamp_ns);
  std::lock_guard<std::mutex> lock(mutex_);
  ++next_deliver_[camera];
  last_t_ns_[camera] = t_ns;
  ++streams_[camera].counters.frames;
  streams_[camera].health = StreamHealth::kStreaming;
}

}  // namespace longmap::drivers::replay
