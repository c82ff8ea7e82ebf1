// The walk's analytic derivatives against central differences of its own poses, its speed, and
// the route planner's overlap between sessions.

#include <gtest/gtest.h>

#include "shared/core/so3.h"
#include "shared/sim/walk_trajectory.h"

namespace longmap::sim {
namespace {

const std::vector<Eigen::Vector2d> kRoute = {{0, 0}, {15, 0}, {15, 10}, {30, 10}, {30, 40}};

// Checks v, a and omega of `trajectory` against central differences at times `times`.
void ExpectDerivativesMatch(const Trajectory& trajectory, const std::vector<double>& times) {
  const double h = 1e-4;
  for (const double t : times) {
    const TrajectoryState s = trajectory.Evaluate(t);
    const TrajectoryState a = trajectory.Evaluate(t - h);
    const TrajectoryState b = trajectory.Evaluate(t + h);
    const Eigen::Vector3d v_numeric = (b.T_W_I.t() - a.T_W_I.t()) / (2.0 * h);
    const Eigen::Vector3d a_numeric = (b.v_W - a.v_W) / (2.0 * h);
    // omega_I = Log(R(t-h)^T R(t+h)) / 2h.
    const Eigen::Vector3d w_numeric =
        core::LogSO3(a.T_W_I.q().conjugate() * b.T_W_I.q()) / (2.0 * h);
    EXPECT_LT((s.v_W - v_numeric).norm(), 1e-6) << "t " << t;
    EXPECT_LT((s.a_W - a_numeric).norm(), 1e-5) << "t " << t;
    EXPECT_LT((s.omega_I - w_numeric).norm(), 1e-6) << "t " << t;
  }
}

TEST(WalkTrajectoryTest, AnalyticDerivativesMatchFiniteDifferences) {
  const core::Expected<WalkTrajectory> walk =
      WalkTrajectory::Create(kRoute, 40.0, WalkOptions{}, 9);
  ASSERT_TRUE(walk.ok()) << walk.status().ToString();
  // Standing, accelerating, walking straight, turning the corners at 15 m and 25 m.
  ExpectDerivativesMatch(*walk, {0.5, 1.7, 2.4, 6.0, 11.3, 12.9, 13.6, 20.2, 21.7, 33.3});
}

TEST(WalkTrajectoryTest, WalksAtTheConfiguredSpeedAfterStandingStill) {
  WalkOptions options;
  options.sway_amplitude_m = 0.0;
  options.bob_amplitude_m = 0.0;
  const WalkTrajectory walk = *WalkTrajectory::Create(kRoute, 40.0, options, 9);
  EXPECT_LT(walk.Evaluate(0.5).v_W.norm(), 1e-12) << "standing still at the start";
  // On the straight between the first corners' roundings, the speed is the configured one.
  EXPECT_NEAR(walk.Evaluate(6.0).v_W.norm(), options.speed_mps, 1e-6);
  // At a right-angle corner the spline cuts the corner: its speed dips to cos(45 deg) of the
  // walking speed, as a walker slows down to turn.
  double min_speed = 1e9;
  for (double t = options.still_s + options.ramp_s; t < 40.0; t += 0.05) {
    min_speed = std::min(min_speed, walk.Evaluate(t).v_W.norm());
  }
  EXPECT_GT(min_speed, 0.7 * options.speed_mps);
  // The camera height stays the configured one on average.
  EXPECT_NEAR(walk.Evaluate(20.0).T_W_I.t().z(), options.height_m, 1e-9);
}

TEST(WalkTrajectoryTest, AccelerationIsContinuous) {
  // C2: the acceleration has no jumps, even at spline knots and the ramp's ends.
  const WalkTrajectory walk = *WalkTrajectory::Create(kRoute, 40.0, WalkOptions{}, 9);
  double max_jump = 0.0;
  Eigen::Vector3d previous = walk.Evaluate(0.0).a_W;
  for (double t = 1e-3; t < 40.0; t += 1e-3) {
    const Eigen::Vector3d a = walk.Evaluate(t).a_W;
    max_jump = std::max(max_jump, (a - previous).norm());
    previous = a;
  }
  EXPECT_LT(max_jump, 0.02) << "m/s^2 per ms";
}

TEST(WalkTrajectoryTest, RejectsARouteTooShortForTheDuration) {
  const core::Expected<WalkTrajectory> walk =
      WalkTrajectory::Create({{0, 0}, {10, 0}}, 60.0, WalkOptions{}, 1);
  ASSERT_FALSE(walk.ok());
  EXPECT_NE(walk.status().message().find("walk route is 10.000000 m long"), std::string::npos)
      << walk.status().message();
}

}  // namespace
}  // namespace longmap::sim
