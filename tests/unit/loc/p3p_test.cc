#include "shared/loc/p3p.h"

#include <random>

#include <gtest/gtest.h>

#include "shared/core/se3.h"

namespace longmap::loc {
namespace {

Eigen::Vector3d RandomUnit(std::mt19937_64* rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Eigen::Vector3d(n(*rng), n(*rng), n(*rng)).normalized();
}

// Three points at 2..20 m along random rays within `max_angle_rad` of the optical axis (+z).
void MakeProblem(std::mt19937_64* rng, double max_angle_rad, core::SE3* T_C_W,
                 std::array<Eigen::Vector3d, 3>* bearings, std::array<Eigen::Vector3d, 3>* points_W) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  core::Vector6d xi;
  for (int i = 0; i < 6; ++i) xi[i] = 3.0 * (u(*rng) - 0.5);
  *T_C_W = core::SE3::Exp(xi);
  for (int i = 0; i < 3; ++i) {
    Eigen::Vector3d ray;
    do {
      ray = RandomUnit(rng);
    } while (std::acos(ray.z()) > max_angle_rad);
    (*bearings)[i] = ray;
    (*points_W)[i] = T_C_W->Inverse() * ((2.0 + 18.0 * u(*rng)) * ray);
  }
}

void ExpectSolvesExactly(double max_angle_rad, int trials) {
  std::mt19937_64 rng(5);
  int found = 0;
  for (int t = 0; t < trials; ++t) {
    core::SE3 T_C_W;
    std::array<Eigen::Vector3d, 3> y, x;
    MakeProblem(&rng, max_angle_rad, &T_C_W, &y, &x);
    const P3PSolutions solutions = SolveP3P(y, x);
    ASSERT_GE(solutions.count, 1) << "trial " << t;
    ASSERT_LE(solutions.count, 4);
    bool has_truth = false;
    for (int s = 0; s < solutions.count; ++s) {
      const CameraPose& pose = solutions.poses[s];
      // Every solution is a rotation that maps each point onto its bearing, in front.
      EXPECT_NEAR((pose.R_C_W.transpose() * pose.R_C_W - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-9);
      EXPECT_NEAR(pose.R_C_W.determinant(), 1.0, 1e-9);
      for (int i = 0; i < 3; ++i) {
        const Eigen::Vector3d p_C = pose.R_C_W * x[i] + pose.t_C_W;
        EXPECT_NEAR((p_C.normalized() - y[i]).norm(), 0.0, 1e-7) << "trial " << t << " solution " << s;
      }
      has_truth |= (pose.R_C_W - T_C_W.R()).norm() < 1e-6 && (pose.t_C_W - T_C_W.t()).norm() < 1e-6;
    }
    found += has_truth;
  }
  EXPECT_EQ(found, trials);
}

TEST(P3PTest, RecoversTheExactPoseAmongAllSolutions) { ExpectSolvesExactly(0.6, 500); }

TEST(P3PTest, WorksForFisheyeRaysBeyondNinetyDegrees) {
  // Rays up to 110 degrees off axis: bearings with negative z, which a pinhole solver cannot take.
  ExpectSolvesExactly(110.0 * M_PI / 180.0, 300);
}

TEST(P3PTest, RejectsDegenerateInput) {
  std::array<Eigen::Vector3d, 3> x = {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(2, 0, 0),
                                      Eigen::Vector3d(3, 0, 0)};  // collinear
  std::array<Eigen::Vector3d, 3> y = {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0.1, 0, 1).normalized(),
                                      Eigen::Vector3d(0.2, 0, 1).normalized()};
  EXPECT_EQ(SolveP3P(y, x).count, 0);
  x[2] = Eigen::Vector3d(1, 1, 0);
  y[1] = y[0];  // coincident bearings
  EXPECT_EQ(SolveP3P(y, x).count, 0);
}

}  // namespace
}  // namespace longmap::loc
