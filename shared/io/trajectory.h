#pragma once

// Trajectories as timestamped poses T_W_B (body B in a world/map frame W), and their text formats:
//   TUM     "t tx ty tz qx qy qz qw" a line, t in seconds, '#' comments
//   KITTI   12 numbers a line (row-major 3x4 [R|t]), no timestamps: poses by index
//   EuRoC   state_groundtruth_estimate0/data.csv: "#timestamp [ns], p_RS_R_x [m], ..., q_RS_w,
//           q_RS_x, q_RS_y, q_RS_z, v_RS_R_x..., b_w..., b_a..." (quaternion w first)
// Readers reject malformed lines with "file:line: ..." and never return a partial trajectory.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "shared/core/se3.h"
#include "shared/core/status.h"
#include "shared/core/time.h"

namespace longmap::io {

enum class TrajectoryFormat { kTum, kKitti, kEuroc };

struct StampedPose {
  core::TimeNs t_ns = 0;  // KITTI: the line index (poses associate by index)
  core::SE3 T_W_B;
  // EuRoC ground truth also carries velocity and biases; absent in TUM and KITTI.
  std::optional<Eigen::Vector3d> v_W;
  std::optional<Eigen::Vector3d> gyro_bias;
  std::optional<Eigen::Vector3d> accel_bias;
};

struct Trajectory {
  TrajectoryFormat source_format = TrajectoryFormat::kTum;
  std::vector<StampedPose> poses;  // in file order; TUM and EuRoC readers require increasing t
};

// "tum", "kitti", "euroc".
const char* TrajectoryFormatName(TrajectoryFormat format);
core::Expected<TrajectoryFormat> TrajectoryFormatFromName(const std::string& name);
// Guesses from the content: 12 numbers a line -> KITTI, comma separated -> EuRoC, 8 -> TUM.
core::Expected<TrajectoryFormat> DetectTrajectoryFormat(const std::string& path);

core::Expected<Trajectory> ReadTrajectory(const std::string& path, TrajectoryFormat format);
// Writes atomically (core/atomic_file.h); TUM with 9 significant decimals, time in seconds.
core::Status WriteTrajectory(const std::string& path, const Trajectory& trajectory,
                             TrajectoryFormat format);

}  // namespace longmap::io
