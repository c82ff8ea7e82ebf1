#pragma once

// Long-run synthetic scenes for the estimator's robustness tests: a rig walks along a corridor
// (a long straight one, or a closed rounded-square loop driven round and round), with landmarks
// on the corridor's walls, floor and ceiling. Unlike synthetic_vio_scene.h's room, points ahead
// stay in view for seconds and leave it for good, as in a real forward-moving session, so the
// window sees landmarks whose tracks have ended. The IMU comes from shared/sim (EuRoC noise
// densities and bias random walk of the rig's ImuCalibration, random initial biases), the
// cameras are shared/sim's EuRoC-like stereo rig. The front end is imitated as in
// synthetic_vio_scene.h, with stretches where it delivers only a handful of features.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "shared/sim/trajectory.h"
#include "tests/unit/vio/synthetic_vio_scene.h"

namespace longmap::vio::testing {

enum class CorridorShape : uint8_t {
  kStraight,  // along +x with a gentle sway (y, z, yaw) for IMU excitation
  kLoop,      // a rounded square of half-sizes loop_half_x_m x loop_half_y_m, counter-clockwise
};

// Frames in [begin_s, end_s) carry at most max_features tracks of cam0 (the continuing ones
// first); tracks dropped there are gone, as a real tracker's would be.
struct FeatureDropout {
  double begin_s = 0.0;
  double end_s = 0.0;
  int max_features = 0;
};

struct CorridorOptions {
  CorridorShape shape = CorridorShape::kStraight;
  double duration_s = 60.0;
  double speed_mps = 1.5;       // straight: constant; loop: the mean over a lap
  double loop_half_x_m = 25.0;  // loop: half extent along x (m)
  double loop_half_y_m = 15.0;  // loop: half extent along y (m)
  double half_width_m = 2.0;    // corridor walls at this lateral distance from the path (m)
  double height_m = 3.0;        // floor at z = 0, ceiling at this height (m)
  double points_per_m2 = 2.0;   // landmark density on walls, floor and ceiling (1/m^2)
  double max_range_m = 30.0;    // points farther from the camera are not detected (m)
  double frame_rate_hz = 20.0;
  double pixel_sigma = 0.7;  // px
  int max_features = 400;    // tracks per frame (cam0), the front end's budget
  std::vector<FeatureDropout> dropouts;
  bool stereo = true;
  uint64_t seed = 11;
};

// The rig's path: body x along the (horizontal) velocity, z up, with a small sway.
class CorridorTrajectory final : public sim::Trajectory {
 public:
  explicit CorridorTrajectory(const CorridorOptions& options);
  sim::TrajectoryState Evaluate(double t_s) const override;
  double duration_s() const override { return options_.duration_s; }

  Eigen::Vector3d Position(double t_s) const;
  // The corridor's centre line, one lap for the loop (covers the whole path).
  std::vector<Eigen::Vector3d> CentreLine(double step_m) const;

 private:
  Eigen::Matrix3d Rotation(double t_s) const;

  CorridorOptions options_;
  double loop_rate_radps_ = 0.0;  // loop: angle parameter per second
};

Scene MakeCorridorScene(const CorridorOptions& options);

}  // namespace longmap::vio::testing
