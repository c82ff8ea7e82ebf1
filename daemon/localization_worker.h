#pragma once

// The localization thread: asynchronous, at its own pace. It takes the newest keyframe-features
// message (a queue of 1: a slow query skips frames instead of lagging behind), queries the map
// with its image and features (loc::FrameLocalizer, through LocalizeKeyframe) and publishes the
// result with the frame's VIO pose. Nothing here can delay the pose stream: the output thread
// fuses whatever results arrive.

#include <atomic>
#include <memory>

#include "iceoryx_posh/popo/publisher.hpp"
#include "iceoryx_posh/popo/subscriber.hpp"
#include "iceoryx_posh/popo/wait_set.hpp"

#include "daemon/daemon_options.h"
#include "daemon/pipeline_stats.h"
#include "daemon/sequence_tracker.h"
#include "daemon/topics.h"
#include "shared/loc/frame_localizer.h"

namespace longmap::daemon {

class LocalizationWorker {
 public:
  LocalizationWorker(const DaemonOptions& options, loc::FrameLocalizer* localizer,
                     PipelineStats* stats);

  void Run(const std::atomic<bool>& stop);
  bool Matched() const;
  // No keyframe waiting.
  bool Idle() const { return !keyframes_.hasData(); }

 private:
  void Query(const KeyframeFeaturesMsg& features);

  loc::FrameLocalizer* localizer_;
  PipelineStats* stats_;
  iox::popo::Subscriber<KeyframeFeaturesMsg> keyframes_;
  iox::popo::Publisher<LocalizationMsg> results_;
  iox::popo::WaitSet<> waitset_;
  SequenceTracker keyframe_sequences_;
  uint64_t result_sequence_ = 0;
};

}  // namespace longmap::daemon
