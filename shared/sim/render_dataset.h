#pragma once

// `longmap sim render`: images rendered along a given trajectory (EuRoC ground truth or TUM) in a
// room built around it (room.h), written as an ASL dataset. With an IMU csv the recorded IMU
// samples inside the trajectory's time span are copied and the given trajectory is the ground
// truth (frames use its poses, interpolated); without, the trajectory is smoothed into a pose
// spline (sampled_trajectory.h) whose exact IMU is synthesized with the rig's noise, and the
// spline is the ground truth.

#include <cstdint>
#include <string>

#include <Eigen/Core>

#include "shared/core/status.h"
#include "shared/sim/imu_synth.h"
#include "shared/sim/renderer.h"
#include "shared/sim/room.h"
#include "shared/sim/session.h"

namespace longmap::sim {

struct RenderDatasetOptions {
  std::string groundtruth_path;  // required
  std::string calib_path;        // empty: DefaultSimRig()
  std::string imu_path;          // empty: synthesize
  uint64_t seed = 1;
  double appearance_change = 0.0;
  double spline_knot_s = 0.1;  // pose spline knot spacing when synthesizing the IMU
  RoomOptions room;
  RenderOptions render;
  SessionOptions session;
  ImuSynthOptions imu;
};

struct RenderDatasetSummary {
  SessionSummary session;
  bool imu_copied = false;
  Eigen::Vector3d room_size_m = Eigen::Vector3d::Zero();
};

core::Expected<RenderDatasetSummary> GenerateRenderedDataset(const std::string& out_dir,
                                                             const RenderDatasetOptions& options,
                                                             bool show_progress = true);

}  // namespace longmap::sim
