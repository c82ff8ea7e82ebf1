#include "daemon/localization_worker.h"

#include "daemon/ipc.h"
#include "daemon/keyframe_localization.h"
#include "shared/core/log.h"

namespace longmap::daemon {
namespace {

int64_t NowNs() { return core::MonotonicClock::Instance().NowNs(); }

}  // namespace

LocalizationWorker::LocalizationWorker(const DaemonOptions& options, loc::FrameLocalizer* localizer,
                                       PipelineStats* stats)
    : localizer_(localizer),
      stats_(stats),
      keyframes_(Service(options.topics.iceoryx_service, kKeyframeInstance),
                 MakeSubscriberOptions(options.queues.keyframes, false)),
      results_(Service(options.topics.iceoryx_service, kLocalizationInstance),
               MakePublisherOptions(false)) {
  auto attach_failed = [](auto) {
    LONGMAP_CHECK(false, "cannot attach a subscriber to the localization waitset");
  };
  waitset_.attachState(keyframes_, iox::popo::SubscriberState::HAS_DATA).or_else(attach_failed);
}

bool LocalizationWorker::Matched() const {
  return keyframes_.getSubscriptionState() == iox::SubscribeState::SUBSCRIBED;
}

void LocalizationWorker::Run(const std::atomic<bool>& stop) {
  const auto timeout = iox::units::Duration::fromMilliseconds(50);
  while (!stop.load(std::memory_order_acquire)) {
    auto taken = keyframes_.take();
    if (taken.has_error()) {
      waitset_.timedWait(timeout);
      continue;
    }
    stats_->keyframes_skipped.fetch_add(keyframe_sequences_.Observe(taken.value()->sequence),
                                        std::memory_order_relaxed);
    Query(*taken.value());
  }
}

void LocalizationWorker::Query(const KeyframeFeaturesMsg& features) {
  const int64_t start_ns = NowNs();
  const core::Expected<loc::FrameLocalization> localized = LocalizeKeyframe(features, localizer_);
  if (!localized.ok()) {
    LONGMAP_LOG_WARN("localization: {}", localized.status().ToString());
    return;
  }
  const loc::FrameLocalization& outcome = *localized;
  if (!outcome.queried) return;
  const int64_t done_ns = NowNs();
  stats_->localization_queries.fetch_add(1, std::memory_order_relaxed);
  stats_->localization_query.Add(core::NsToMilliseconds(done_ns - start_ns));
  stats_->map_generation.store(outcome.map_generation, std::memory_order_relaxed);

  const loc::LocalizationResult& r = outcome.result;
  LocalizationMsg msg{};
  msg.sequence = ++result_sequence_;
  msg.frame_sequence = features.frame_sequence;
  msg.t_ns = features.t_ns;
  msg.query_start_ns = start_ns;
  msg.query_done_ns = done_ns;
  msg.status = static_cast<uint8_t>(r.status);
  msg.num_matches = r.num_matches;
  msg.num_correspondences = r.num_correspondences;
  msg.num_inliers = static_cast<int32_t>(r.inliers.size());
  msg.map_generation = outcome.map_generation;
  if (r.localized() && r.T_G_I) {
    stats_->localization_successes.fetch_add(1, std::memory_order_relaxed);
    msg.has_T_G_I = 1;
    const core::SE3& T = *r.T_G_I;
    msg.q_G_I[0] = T.q().x();
    msg.q_G_I[1] = T.q().y();
    msg.q_G_I[2] = T.q().z();
    msg.q_G_I[3] = T.q().w();
    for (int i = 0; i < 3; ++i) msg.p_G_I[i] = T.t()[i];
    if (r.covariance_I) {
      for (int i = 0; i < 36; ++i) msg.covariance_I[i] = (*r.covariance_I)(i / 6, i % 6);
    }
  }
  for (int i = 0; i < 4; ++i) msg.q_M_I[i] = features.q_M_I[i];
  for (int i = 0; i < 3; ++i) msg.p_M_I[i] = features.p_M_I[i];
  msg.detect_ms = outcome.detect_ms;
  msg.describe_ms = outcome.describe_ms;
  msg.retrieval_ms = r.timings.retrieval_ms;
  msg.covisibility_ms = r.timings.covisibility_ms;
  msg.pose_ms = r.timings.pose_ms;
  msg.total_ms = r.timings.total_ms;
  results_.publishCopyOf(msg).or_else([](auto) {});
}

}  // namespace longmap::daemon
