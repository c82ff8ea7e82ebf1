#pragma once

// Trajectories as timestamped poses T_W_B (body B in a world/map frame W), and their text formats:
//   TUM     "t tx ty tz qx qy qz qw" a line, t in seconds, '#' comments
//   KITTI   12 numbers a line (row-major 3x4 [R|t]), no timestamps: poses by index
//   EuRoC   state_groundtruth_estimate0/data.csv: "#timestamp [ns], p_RS_R_x [m], ..., q_RS_w,
//           q_RS_x, q_RS_y, q_RS_z, v_RS_R_x..., b_w..., b_a..." (quaternion w first), 17 fields;
//           the 8-field pose-only form "timestamp, p_x, p_y, p_z, q_w, q_x, q_y, q_z" too.
// Readers reject malformed lines with "file:line: ..." and never return a partial trajectory.
// Every format skips blank lines and lines starting with '#'. A quaternion must have norm 1 within
// kQuaternionNormTolerance and a KITTI rotation block must be a rotation within
// kRotationTolerance (it is then projected onto SO(3)): anything further off is a broken file, not
// rounding.

#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "shared/core/se3.h"
#include "shared/core/status.h"
#include "shared/core/time.h"

namespace longmap::io {

enum class TrajectoryFormat { kTum, kKitti, kEuroc };

// | |q| - 1 | allowed on read; a file printed with 4 decimals is off by < 1e-4.
constexpr double kQuaternionNormTolerance = 1e-2;
// Frobenius norm of R^T R - I allowed for a KITTI rotation block, and det(R) must be positive.
constexpr double kRotationTolerance = 1e-2;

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

// The pose at t_ns, linearly interpolated (core::Interpolate) between the two poses around it when
// they are at most max_gap_ns apart; an exact stamp is that pose. nullopt before the first pose,
// after the last, or across a longer gap. `trajectory` must be in increasing time.
std::optional<core::SE3> InterpolatePose(
    const Trajectory& trajectory, core::TimeNs t_ns,
    core::TimeNs max_gap_ns = std::numeric_limits<core::TimeNs>::max());

// "tum", "kitti", "euroc".
const char* TrajectoryFormatName(TrajectoryFormat format);
core::Expected<TrajectoryFormat> TrajectoryFormatFromName(const std::string& name);
// Guesses from the first data line: comma separated -> EuRoC, 12 numbers -> KITTI, 8 -> TUM.
core::Expected<TrajectoryFormat> DetectTrajectoryFormat(const std::string& path);
// The same on text already in memory; `path` only names it in messages.
core::Expected<TrajectoryFormat> DetectTrajectoryFormatFromText(std::string_view text,
                                                                const std::string& path);

// A file with no pose is an error ("file: no poses"): evaluating nothing is always a mistake.
core::Expected<Trajectory> ReadTrajectory(const std::string& path, TrajectoryFormat format);
// Detects the format from the content, then reads it.
core::Expected<Trajectory> ReadTrajectoryDetectingFormat(const std::string& path);
// Parses `text` (the contents of `path`, which only names it in messages).
core::Expected<Trajectory> ParseTrajectory(std::string_view text, const std::string& path,
                                           TrajectoryFormat format);

// Writes atomically (core/atomic_file.h). Times are exact: TUM seconds with 9 decimals, EuRoC
// integer ns; other numbers in the shortest form that reads back to the same double. EuRoC is
// written with 17 fields when every pose has velocity and biases, else in the 8-field form. KITTI
// drops the timestamps.
core::Status WriteTrajectory(const std::string& path, const Trajectory& trajectory,
                             TrajectoryFormat format);
// The text WriteTrajectory writes.
std::string FormatTrajectory(const Trajectory& trajectory, TrajectoryFormat format);
// The same in pieces, for a writer that streams poses as they come: FormatTrajectory's text is
// the header followed by one line per pose. full_euroc: the 17-field EuRoC form (every pose must
// then have velocity and biases), else the 8-field one; other formats ignore it.
std::string FormatTrajectoryHeader(TrajectoryFormat format, bool full_euroc = false);
void AppendTrajectoryLine(const StampedPose& pose, TrajectoryFormat format, bool full_euroc,
                          std::string* out);

}  // namespace longmap::io
