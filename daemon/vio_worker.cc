#include "daemon/vio_worker.h"

#include <chrono>
#include <cstring>
#include <thread>

#include "daemon/ipc.h"
#include "daemon/odom_covariance.h"
#include "shared/core/log.h"
#include "shared/loc/frame_localizer.h"

namespace longmap::daemon {
namespace {

int64_t NowNs() { return core::MonotonicClock::Instance().NowNs(); }

void StorePose(const core::SE3& T, double* q, double* p) {
  q[0] = T.q().x();
  q[1] = T.q().y();
  q[2] = T.q().z();
  q[3] = T.q().w();
  for (int i = 0; i < 3; ++i) p[i] = T.t()[i];
}

}  // namespace

core::Expected<std::unique_ptr<VioWorker>> VioWorker::Create(const DaemonOptions& options,
                                                             const sensors::Rig& rig, bool block,
                                                             PipelineStats* stats) {
  LONGMAP_ASSIGN_OR_RETURN(std::unique_ptr<vio::Odometry> odometry,
                           vio::Odometry::Create(rig, options.vio));
  return std::unique_ptr<VioWorker>(new VioWorker(options, block, stats, std::move(odometry)));
}

VioWorker::VioWorker(const DaemonOptions& options, bool block, PipelineStats* stats,
                     std::unique_ptr<vio::Odometry> odometry)
    : options_(options),
      stats_(stats),
      engine_(std::move(odometry)),
      frames_(Service(options.topics.iceoryx_service, kFramesInstance),
              MakeSubscriberOptions(options.queues.frames, block)),
      imu_(Service(options.topics.iceoryx_service, kImuInstance),
           MakeSubscriberOptions(options.queues.imu_batches, block)),
      odometry_(Service(options.topics.iceoryx_service, kOdometryInstance),
                MakePublisherOptions(false)),
      keyframes_(Service(options.topics.iceoryx_service, kKeyframeInstance),
                 MakePublisherOptions(false)) {
  waitset_.attachState(frames_, iox::popo::SubscriberState::HAS_DATA).or_else([](auto) {
    LONGMAP_CHECK(false, "cannot attach the frames subscriber to the VIO waitset");
  });
}

bool VioWorker::Matched() const {
  return frames_.getSubscriptionState() == iox::SubscribeState::SUBSCRIBED &&
         imu_.getSubscriptionState() == iox::SubscribeState::SUBSCRIBED;
}

void VioWorker::DrainImu() {
  while (true) {
    auto taken = imu_.take();
    if (taken.has_error()) return;
    const ImuBatchMsg& batch = *taken.value();
    stats_->imu_batches_dropped.fetch_add(imu_sequences_.Observe(batch.sequence),
                                          std::memory_order_relaxed);
    for (int i = 0; i < batch.count && i < kMaxImuPerBatch; ++i) {
      const ImuSampleMsg& m = batch.samples[i];
      sensors::ImuSample s;
      s.t_ns = m.t_ns;
      s.accel_mps2 = Eigen::Vector3d(m.accel_mps2[0], m.accel_mps2[1], m.accel_mps2[2]);
      s.gyro_radps = Eigen::Vector3d(m.gyro_radps[0], m.gyro_radps[1], m.gyro_radps[2]);
      // A non-finite or non-increasing sample is refused and leaves the engine as it was.
      if (!engine_->AddImu(s).ok()) stats_->vio_errors.fetch_add(1, std::memory_order_relaxed);
    }
  }
}

void VioWorker::Run(const std::atomic<bool>& stop) {
  const auto timeout = iox::units::Duration::fromMilliseconds(50);
  while (!stop.load(std::memory_order_acquire)) {
    if (stall_after_frames_ > 0 &&
        stats_->frames_processed.load(std::memory_order_relaxed) >= stall_after_frames_) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));  // the test hook: stuck
      continue;
    }
    auto taken = frames_.take();
    if (taken.has_error()) {
      DrainImu();  // keep the IMU queue short while no frame comes
      waitset_.timedWait(timeout);
      continue;
    }
    const int64_t taken_ns = NowNs();
    // The sensor publishes a frame's IMU before the frame: it is all queued by now.
    DrainImu();
    ProcessFrame(*taken.value(), taken_ns);
  }
}

void VioWorker::ProcessFrame(const FrameMsg& frame, int64_t taken_ns) {
  stats_->frames_dropped.fetch_add(frame_sequences_.Observe(frame.sequence),
                                   std::memory_order_relaxed);
  stats_->driver_to_vio.Add(core::NsToMilliseconds(taken_ns - frame.published_ns));

  std::vector<cv::Mat> images;
  images.reserve(static_cast<size_t>(frame.num_cameras));
  for (int c = 0; c < frame.num_cameras; ++c) {
    const CameraImage& image = frame.cameras[c];
    // A view into shared memory: the frontend copies what it keeps (the pyramid).
    images.emplace_back(image.height, image.width, CV_8UC1, const_cast<uint8_t*>(image.pixels),
                        static_cast<size_t>(image.stride));
  }
  OdometryMsg odometry{};
  odometry.frame_sequence = frame.sequence;
  odometry.t_ns = frame.t_ns;
  odometry.frame_published_ns = frame.published_ns;
  odometry.vio_start_ns = taken_ns;
  odometry.status = static_cast<uint8_t>(OdometryStatus::kInitializing);

  auto added = engine_->AddFrame(frame.t_ns, images);
  if (!added.ok()) {
    stats_->vio_errors.fetch_add(1, std::memory_order_relaxed);
    LONGMAP_LOG_WARN("VIO refused frame {}: {}", frame.sequence, added.status().ToString());
  }
  const vio::VioResult* result = added.ok() ? &added->vio : nullptr;
  if (result != nullptr) {
    odometry.frontend_ms = added->timing.frontend_ms;
    odometry.estimator_ms = added->timing.estimator_ms;
    odometry.status = static_cast<uint8_t>(result->status);
    odometry.is_keyframe = result->is_keyframe ? 1 : 0;
    odometry.num_tracked = result->num_tracked_landmarks;
    odometry.num_resets = result->num_resets;
    StorePose(result->state.T_M_I, odometry.q_M_I, odometry.p_M_I);
    odometry.has_covariance = result->covariance.has_value() ? 1 : 0;
    if (result->covariance) PackCovariance(*result->covariance, odometry.covariance);
    for (int i = 0; i < 3; ++i) {
      odometry.v_M[i] = result->state.v_M[i];
      odometry.gyro_bias[i] = result->state.gyro_bias[i];
      odometry.accel_bias[i] = result->state.accel_bias[i];
    }
    stats_->vio_status.store(odometry.status, std::memory_order_relaxed);
    stats_->vio_resets.store(static_cast<uint64_t>(result->num_resets), std::memory_order_relaxed);
    if (result->status == vio::VioStatus::kTracking) {
      stats_->vio_tracking_frames.fetch_add(1, std::memory_order_relaxed);
      stats_->vio_tracked_landmarks.fetch_add(static_cast<uint64_t>(result->num_tracked_landmarks),
                                              std::memory_order_relaxed);
      if (result->num_tracked_landmarks >
          stats_->vio_max_tracked_landmarks.load(std::memory_order_relaxed)) {
        stats_->vio_max_tracked_landmarks.store(result->num_tracked_landmarks,
                                                std::memory_order_relaxed);
      }
    }
  }
  odometry.sequence = ++odometry_sequence_;
  odometry.vio_done_ns = NowNs();
  odometry_.publishCopyOf(odometry).or_else([](auto) {});
  stats_->vio.Add(core::NsToMilliseconds(odometry.vio_done_ns - taken_ns));
  stats_->frames_processed.fetch_add(1, std::memory_order_release);

  if (result != nullptr && result->status == vio::VioStatus::kTracking) {
    PublishKeyframe(frame, *added);
  }
  // A keyframe's deferred marginalization and covariance, in the gap before the next frame
  // rather than in the next frame's latency (vio_estimator.h).
  engine_->RunPendingWork();
}

void VioWorker::PublishKeyframe(const FrameMsg& frame, const vio::OdometryResult& result) {
  const double rate_hz = options_.localization.rate_hz;
  if (rate_hz <= 0.0) return;
  const int64_t period_ns = core::SecondsToNs(1.0 / rate_hz);
  // A small tolerance keeps a 4 Hz query rate on a 20 Hz camera at every 5th frame.
  if (last_keyframe_t_ns_ && frame.t_ns - *last_keyframe_t_ns_ < period_ns - period_ns / 20) return;
  const features::FrameFeatures& features = result.features;
  if (features.size() == 0) return;
  auto loan = keyframes_.loan();
  if (loan.has_error()) return;
  auto& msg = loan.value();
  msg->sequence = ++keyframe_sequence_;
  msg->frame_sequence = frame.sequence;
  msg->t_ns = frame.t_ns;
  StorePose(result.vio.state.T_M_I, msg->q_M_I, msg->p_M_I);
  msg->camera_index = 0;
  // The localizer's own selection rule, to the message's capacity; it applies its max_keypoints.
  const std::vector<uint32_t> order =
      loc::LongestTracksFirst(features.track_lengths, kMaxKeypoints);
  for (size_t k = 0; k < order.size(); ++k) {
    const size_t i = order[k];
    msg->track_ids[k] = features.track_ids[i].value();
    msg->u_px[k] = features.points_px[i].x;
    msg->v_px[k] = features.points_px[i].y;
    msg->track_lengths[k] = features.track_lengths[i];
  }
  msg->count = static_cast<int32_t>(order.size());
  const CameraImage& from = frame.cameras[0];
  CameraImage& to = msg->image;
  to.width = from.width;
  to.height = from.height;
  to.stride = from.stride;
  to.device_sequence = from.device_sequence;
  std::memcpy(to.pixels, from.pixels, static_cast<size_t>(from.stride) * from.height);
  msg->published_ns = NowNs();
  msg.publish();
  last_keyframe_t_ns_ = frame.t_ns;
  stats_->keyframes_published.fetch_add(1, std::memory_order_relaxed);
}

}  // namespace longmap::daemon
