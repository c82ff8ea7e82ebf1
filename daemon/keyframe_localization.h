#pragma once

// The localization thread's query without the thread or iceoryx: a keyframe-features message
// (its image and tracked features, topics.h) into loc::FrameLocalizer, which picks, describes
// and localizes them. Apart so a test can run the daemon's exact path on a frame and compare it
// with `longmap localize`'s.

#include "daemon/topics.h"
#include "shared/core/status.h"
#include "shared/loc/frame_localizer.h"

namespace longmap::daemon {

core::Expected<loc::FrameLocalization> LocalizeKeyframe(const KeyframeFeaturesMsg& features,
                                                        loc::FrameLocalizer* localizer);

}  // namespace longmap::daemon
