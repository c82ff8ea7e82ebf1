#pragma once

// A person walking a route with a handheld rig: a uniform cubic B-spline (C2) through control
// points spaced evenly along the route, walked at constant speed after standing still and a
// smooth (C2) start, with the camera looking along the path plus the small motions of a hand and
// a gait (vertical bob at the step frequency, sway, yaw/pitch/roll wobble). Everything is an
// analytic function of time, so the IMU is exact.
//
// Body frame I: x forward, y left, z up. R_W_I = Rz(yaw) Ry(pitch) Rx(roll), pitch > 0 looks
// down. With Z-Y-X Euler angles (psi, theta, phi) the body rate is
//   omega_I = [phi' - psi' sin(theta),
//              theta' cos(phi) + psi' sin(phi) cos(theta),
//              -theta' sin(phi) + psi' cos(phi) cos(theta)].

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "shared/core/status.h"
#include "shared/sim/jet.h"
#include "shared/sim/trajectory.h"

namespace longmap::sim {

struct WalkOptions {
  double speed_mps = 1.25;          // walking speed once under way
  double still_s = 1.0;             // standing still at the start (IMU initialization)
  double ramp_s = 2.0;              // from standing to walking speed, C2 (quintic smoothstep)
  double control_spacing_m = 1.0;   // B-spline control points along the route; corners round
                                    // over about two spacings
  double height_m = 1.55;           // IMU above the ground
  double pitch_deg = 4.0;           // mean downward look
  double heading_offset_deg = 0.0;  // constant yaw away from the path direction
  double step_frequency_hz = 1.8;   // gait
  double bob_amplitude_m = 0.012;   // vertical bob at the step frequency, while walking
  double sway_amplitude_m = 0.01;   // slow hand drift in x, y, z
  double yaw_wobble_deg = 2.0;      // slow look-around amplitude
  double pitch_wobble_deg = 1.0;
  double roll_wobble_deg = 1.0;

  core::Status Validate() const;
};

class WalkTrajectory final : public Trajectory {
 public:
  // `route`: the polyline to follow (W, xy; z is the ground at 0). Fails when the route is
  // shorter than the walk needs.
  static core::Expected<WalkTrajectory> Create(const std::vector<Eigen::Vector2d>& route,
                                               double duration_s, const WalkOptions& options,
                                               uint64_t seed);

  TrajectoryState Evaluate(double t_s) const override;
  double duration_s() const override { return duration_s_; }
  // Route length needed for a walk of `duration_s` (with spline margins).
  static double RequiredRouteLength(double duration_s, const WalkOptions& options);

 private:
  struct Wobble {
    double amplitude;  // m or rad
    double frequency_hz;
    double phase_rad;
    bool gait;  // scaled by the walking activity (zero while standing)
  };
  WalkTrajectory() = default;
  // Spline parameter u(t) (segments) and the walking activity e(t) in [0, 1], as jets.
  void Progress(double t_s, Jet2* u, Jet2* activity) const;
  Jet2 SumWobbles(const std::vector<Wobble>& wobbles, const Jet2& activity, double t_s) const;

  WalkOptions options_;
  double duration_s_ = 0.0;
  std::vector<Eigen::Vector2d> control_;  // B-spline control points
  std::vector<Wobble> wobble_x_, wobble_y_, wobble_z_, wobble_yaw_, wobble_pitch_, wobble_roll_;
};

}  // namespace longmap::sim
