// Trajectories from sampled poses: the pose spline's derivatives against finite differences, its
// closeness to the samples, and linear interpolation between samples.

#include <gtest/gtest.h>

#include <cmath>

#include "shared/core/so3.h"
#include "shared/sim/sampled_trajectory.h"

namespace longmap::sim {
namespace {

// A smooth flight: a circle in xy, bobbing in z, turning and rolling, sampled at 200 Hz.
io::Trajectory SmoothSamples(double duration_s) {
  io::Trajectory t;
  for (int k = 0; k * 0.005 <= duration_s; ++k) {
    const double s = k * 0.005;
    io::StampedPose p;
    p.t_ns = 5'000'000'000LL + k * 5'000'000LL;
    const Eigen::Vector3d position(3.0 * std::cos(0.3 * s), 2.0 * std::sin(0.3 * s),
                                   1.0 + 0.2 * std::sin(s));
    const Eigen::Vector3d rotation(0.1 * std::sin(0.7 * s), 0.05 * std::cos(s), 0.3 * s);
    p.T_W_B = core::SE3(core::ExpSO3(rotation), position);
    t.poses.push_back(p);
  }
  return t;
}

TEST(PoseSplineTrajectoryTest, DerivativesMatchFiniteDifferences) {
  const PoseSplineTrajectory spline = *PoseSplineTrajectory::Create(SmoothSamples(10.0), 0.1);
  EXPECT_NEAR(spline.duration_s(), 10.0, 1e-9);
  const double h = 1e-5;
  for (const double t : {0.33, 2.0, 4.71, 7.77, 9.5}) {
    const TrajectoryState s = spline.Evaluate(t);
    const TrajectoryState a = spline.Evaluate(t - h), b = spline.Evaluate(t + h);
    EXPECT_LT((s.v_W - (b.T_W_I.t() - a.T_W_I.t()) / (2 * h)).norm(), 1e-6) << t;
    EXPECT_LT((s.a_W - (b.v_W - a.v_W) / (2 * h)).norm(), 1e-4) << t;
    EXPECT_LT((s.omega_I - core::LogSO3(a.T_W_I.q().conjugate() * b.T_W_I.q()) / (2 * h)).norm(),
              1e-6)
        << t;
  }
}

TEST(PoseSplineTrajectoryTest, StaysCloseToSmoothSamples) {
  const io::Trajectory samples = SmoothSamples(10.0);
  const PoseSplineTrajectory spline = *PoseSplineTrajectory::Create(samples, 0.1);
  // Away from the ends (where the control poses are clamped), a 0.1 s B-spline deviates from
  // a smooth motion by ~knot^2 * acceleration / 6: a fraction of a millimetre here.
  for (size_t k = 100; k + 100 < samples.poses.size(); k += 37) {
    const double t = 0.005 * static_cast<double>(k);
    const core::SE3 T = spline.Evaluate(t).T_W_I;
    EXPECT_LT((T.t() - samples.poses[k].T_W_B.t()).norm(), 1e-3) << t;
    EXPECT_LT(core::AngularDistance(T.q(), samples.poses[k].T_W_B.q()), 1e-3) << t;
  }
}

TEST(InterpolatedTrajectoryTest, InterpolatesBetweenSamplesAndClampsOutside) {
  io::Trajectory t;
  t.poses.push_back(
      {0, core::SE3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0, 0)), {}, {}, {}});
  t.poses.push_back({2'000'000'000,
                     core::SE3(core::ExpSO3(Eigen::Vector3d(0, 0, 1.0)), Eigen::Vector3d(2, 0, 0)),
                     {},
                     {},
                     {}});
  const InterpolatedTrajectory traj = *InterpolatedTrajectory::Create(t);
  EXPECT_DOUBLE_EQ(traj.duration_s(), 2.0);
  const core::SE3 mid = traj.Evaluate(0.5).T_W_I;
  EXPECT_NEAR(mid.t().x(), 0.5, 1e-12);
  EXPECT_NEAR(core::LogSO3(mid.q()).z(), 0.25, 1e-12);
  EXPECT_NEAR(traj.Evaluate(5.0).T_W_I.t().x(), 2.0, 1e-12);
  io::Trajectory bad = t;
  bad.poses[1].t_ns = 0;
  const auto rejected = InterpolatedTrajectory::Create(bad);
  ASSERT_FALSE(rejected.ok());
  EXPECT_EQ(rejected.status().message(), "trajectory timestamps must increase (pose 1)");
}

}  // namespace
}  // namespace longmap::sim
