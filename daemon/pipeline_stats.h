#pragma once

// Counters and latency samples the pipeline threads share: each field has one writer thread
// (named), any thread reads. The report and the DDS status are built from them.

#include <atomic>
#include <cstdint>

#include "daemon/latency_stats.h"

namespace longmap::daemon {

struct PipelineStats {
  // Sensor thread.
  std::atomic<uint64_t> frames_in{0};           // frames bundled (published or lost at the loan)
  std::atomic<uint64_t> frames_loan_failed{0};  // no shared-memory chunk: frame lost at the source
  std::atomic<uint64_t> imu_batches_in{0};
  std::atomic<uint64_t> sync_unmatched{0};  // camera frames without partners
  std::atomic<int64_t> last_frame_in_ns{0};
  // VIO thread.
  std::atomic<uint64_t> frames_processed{0};
  std::atomic<uint64_t> frames_dropped{0};  // sequence gaps of the frames topic at VIO
  std::atomic<uint64_t> imu_batches_dropped{0};
  std::atomic<uint64_t> vio_tracking_frames{0};
  std::atomic<uint64_t> vio_tracked_landmarks{0};  // summed over the tracking frames
  std::atomic<int> vio_max_tracked_landmarks{0};   // in one tracking frame
  std::atomic<uint64_t> vio_resets{0};
  std::atomic<uint8_t> vio_status{0};
  std::atomic<uint64_t> keyframes_published{0};
  std::atomic<uint64_t> vio_errors{0};  // IMU samples and frames the VIO engine refused
  // Localization thread.
  std::atomic<uint64_t> keyframes_skipped{0};  // replaced by newer ones while querying
  std::atomic<uint64_t> localization_queries{0};
  std::atomic<uint64_t> localization_successes{0};
  std::atomic<uint32_t> map_generation{0};
  // Output thread.
  std::atomic<uint64_t> odometry_received{0};
  std::atomic<uint64_t> odometry_dropped{0};
  std::atomic<uint64_t> localization_results_dropped{0};
  std::atomic<uint64_t> poses_published{0};
  std::atomic<uint64_t> poses_localized{0};
  std::atomic<uint64_t> poses_after_first_localization{0};
  std::atomic<int64_t> last_odometry_ns{0};  // host time the output thread last got one
  std::atomic<uint64_t> frames_in_at_last_odometry{0};
  // Main thread.
  std::atomic<uint64_t> map_reloads{0};
  std::atomic<uint64_t> map_reloads_rejected{0};

  LatencyRecorder end_to_end;          // frame published -> DDS pose written (output thread)
  LatencyRecorder driver_to_vio;       // frame published -> VIO took it (VIO thread)
  LatencyRecorder vio;                 // VIO took it -> odometry published (VIO thread)
  LatencyRecorder output;              // odometry published -> DDS pose written (output thread)
  LatencyRecorder localization_query;  // BRISK + query (localization thread)
};

}  // namespace longmap::daemon
