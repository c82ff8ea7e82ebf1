#include "drivers/frame_synchronizer.h"

#include <algorithm>
#include <limits>
#include <string>

#include "shared/core/check.h"

namespace longmap::drivers {

core::Status FrameSynchronizerOptions::Validate() const {
  if (num_cameras < 1) {
    return core::InvalidArgument("FrameSynchronizerOptions.num_cameras: expected >= 1, got " +
                                 std::to_string(num_cameras));
  }
  if (tolerance_ns < 0) {
    return core::InvalidArgument("FrameSynchronizerOptions.tolerance_ns: expected >= 0, got " +
                                 std::to_string(tolerance_ns));
  }
  if (max_buffered_per_camera < 1) {
    return core::InvalidArgument(
        "FrameSynchronizerOptions.max_buffered_per_camera: expected >= 1, got " +
        std::to_string(max_buffered_per_camera));
  }
  return core::Status::Ok();
}

core::Expected<FrameSynchronizer> FrameSynchronizer::Create(FrameSynchronizerOptions options) {
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  return FrameSynchronizer(options);
}

FrameSynchronizer::FrameSynchronizer(FrameSynchronizerOptions options) : options_(options) {
  Reset();
}

void FrameSynchronizer::Reset() {
  buffers_.assign(options_.num_cameras, {});
  last_t_ns_.assign(options_.num_cameras, 0);
  seen_.assign(options_.num_cameras, false);
}

void FrameSynchronizer::Add(CameraFrame&& frame, std::vector<FrameBundle>* out) {
  LONGMAP_CHECK(out != nullptr, "FrameSynchronizer::Add needs an output vector");
  const int c = frame.camera_index;
  if (c < 0 || c >= options_.num_cameras) {
    ++counters_.bad_camera;
    return;
  }
  frame.t_ns += options_.time_offset_ns;
  if (seen_[c] && frame.t_ns <= last_t_ns_[c]) {
    ++counters_.out_of_order;
    return;
  }
  seen_[c] = true;
  last_t_ns_[c] = frame.t_ns;
  buffers_[c].push_back(std::move(frame));
  if (static_cast<int>(buffers_[c].size()) > options_.max_buffered_per_camera) {
    buffers_[c].pop_front();
    ++counters_.unmatched;
  }

  for (;;) {
    int earliest = -1;
    core::TimeNs latest_front_ns = std::numeric_limits<core::TimeNs>::min();
    bool any_empty = false;
    for (int i = 0; i < options_.num_cameras; ++i) {
      if (buffers_[i].empty()) {
        any_empty = true;
        continue;
      }
      const core::TimeNs t = buffers_[i].front().t_ns;
      if (earliest < 0 || t < buffers_[earliest].front().t_ns) earliest = i;
      latest_front_ns = std::max(latest_front_ns, t);
    }
    if (earliest < 0) return;
    const core::TimeNs t_min = buffers_[earliest].front().t_ns;
    if (latest_front_ns - t_min > options_.tolerance_ns) {
      // Another camera is already past this frame's tolerance: it can never be matched.
      buffers_[earliest].pop_front();
      ++counters_.unmatched;
      continue;
    }
    if (any_empty) return;  // all fronts agree so far; wait for the missing cameras
    FrameBundle bundle;
    bundle.frames.reserve(options_.num_cameras);
    for (int i = 0; i < options_.num_cameras; ++i) {
      bundle.frames.push_back(std::move(buffers_[i].front()));
      buffers_[i].pop_front();
    }
    bundle.t_ns = bundle.frames[0].t_ns;
    out->push_back(std::move(bundle));
    ++counters_.bundles;
  }
}

}  // namespace longmap::drivers
