#include "shared/features/relative_pose_ransac.h"

#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "shared/core/se3.h"
#include "shared/core/so3.h"
#include "shared/features/epipolar.h"

namespace longmap::features {
namespace {

constexpr double kFocalPx = 400.0;
constexpr double kDegToRad = std::numbers::pi / 180.0;

// Correspondences of random points 2-10 m away within max_angle_deg of C0's axis, seen from C0
// and C1, with Gaussian bearing noise (noise_px at kFocalPx), and hand-planted outliers: every
// `outlier_every`-th correspondence has its C1 bearing pushed off the true epipolar plane by
// 4-20 px.
struct Correspondences {
  std::vector<Eigen::Vector3d> f0, f1;
  std::vector<uint8_t> planted;  // 1 = outlier
  int num_planted = 0;
};

Correspondences Make(const core::SE3& T_C1_C0, int n, double max_angle_deg, double noise_px,
                     int outlier_every, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, noise_px / kFocalPx);
  Correspondences c;
  while (static_cast<int>(c.f0.size()) < n) {
    // Uniform direction in the cone, depth 2..10 m.
    const double theta = std::acos(1.0 - unit(rng) * (1.0 - std::cos(max_angle_deg * kDegToRad)));
    const double phi = 2.0 * std::numbers::pi * unit(rng);
    const Eigen::Vector3d dir(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                              std::cos(theta));
    const Eigen::Vector3d p_C0 = (2.0 + 8.0 * unit(rng)) * dir;
    const Eigen::Vector3d p_C1 = T_C1_C0 * p_C0;
    const Eigen::Vector3d jitter0(noise(rng), noise(rng), noise(rng));
    const Eigen::Vector3d jitter1(noise(rng), noise(rng), noise(rng));
    Eigen::Vector3d f0 = (dir + jitter0).normalized();
    Eigen::Vector3d f1 = (p_C1.normalized() + jitter1).normalized();
    const bool outlier = outlier_every > 0 && c.f0.size() % outlier_every == 0;
    if (outlier) {
      // Off the plane spanned by t and R f0; with t = 0, away from R f0 in a random direction
      // (a common direction would look like the parallax of some translation).
      Eigen::Vector3d normal = T_C1_C0.t().cross(T_C1_C0.q() * dir);
      if (normal.norm() < 1e-9) {
        const double a = 2.0 * std::numbers::pi * unit(rng);
        normal = (T_C1_C0.q() * dir).cross(Eigen::Vector3d(std::cos(a), std::sin(a), 0.3));
      }
      normal.normalize();
      const double offset_px = (4.0 + 16.0 * unit(rng)) * (unit(rng) < 0.5 ? -1.0 : 1.0);
      f1 = (f1 + normal * std::tan(offset_px / kFocalPx)).normalized();
    }
    c.f0.push_back(f0);
    c.f1.push_back(f1);
    c.planted.push_back(outlier);
    c.num_planted += outlier;
  }
  return c;
}

// Every planted outlier rejected, at most `max_lost` true inliers lost.
void ExpectSeparated(const Correspondences& c, const RelativePoseRansacResult& r, int max_lost) {
  ASSERT_TRUE(r.estimated);
  int lost = 0;
  for (size_t k = 0; k < c.f0.size(); ++k) {
    if (c.planted[k]) {
      EXPECT_EQ(r.inliers[k], 0) << "planted outlier " << k << " kept";
    } else {
      lost += r.inliers[k] == 0;
    }
  }
  EXPECT_LE(lost, max_lost);
  EXPECT_EQ(r.num_inliers, static_cast<int>(c.f0.size()) - c.num_planted - lost);
}

const core::SE3 kMotion(core::ExpSO3(Eigen::Vector3d(0.03, -0.08, 0.02)),
                        Eigen::Vector3d(0.25, -0.05, 0.1));

double AngleToLine(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::min(1.0, std::abs(a.normalized().dot(b.normalized()))));
}

TEST(TwoPointRansacTest, RejectsPlantedOutliersAndRecoversTheTranslationDirection) {
  const Correspondences c = Make(kMotion, 500, 40.0, 0.2, /*outlier_every=*/4, /*seed=*/1);
  ASSERT_EQ(c.num_planted, 125);
  const auto r = TwoPointRansac(c.f0, c.f1, kMotion.R(), kFocalPx, RelativePoseRansacOptions());
  ExpectSeparated(c, r, /*max_lost=*/5);
  EXPECT_FALSE(r.pure_rotation);
  EXPECT_LT(AngleToLine(r.t_dir_C1, kMotion.t()), 1.0 * kDegToRad);
  EXPECT_LT(r.iterations, 50);  // 25% outliers: ~11 samples of two for 99.9%
}

TEST(TwoPointRansacTest, PureRotationKeepsEveryTrackAndSaysSo) {
  const core::SE3 rotation(kMotion.q(), Eigen::Vector3d::Zero());
  const Correspondences c = Make(rotation, 300, 40.0, 0.2, /*outlier_every=*/5, /*seed=*/2);
  const auto r = TwoPointRansac(c.f0, c.f1, rotation.R(), kFocalPx, RelativePoseRansacOptions());
  ExpectSeparated(c, r, /*max_lost=*/3);
  EXPECT_TRUE(r.pure_rotation);
  EXPECT_EQ(r.t_dir_C1, Eigen::Vector3d::Zero());
}

TEST(TwoPointRansacTest, WorksOnFisheyeBearingsBeyondNinetyDegrees) {
  // Up to 100 deg off the axis: bearings with z < 0, which no image plane represents.
  const Correspondences c = Make(kMotion, 400, 100.0, 0.2, /*outlier_every=*/5, /*seed=*/3);
  int behind = 0;
  for (const auto& f : c.f0) behind += f.z() < 0.0;
  ASSERT_GT(behind, 20);
  const auto r = TwoPointRansac(c.f0, c.f1, kMotion.R(), kFocalPx, RelativePoseRansacOptions());
  ExpectSeparated(c, r, /*max_lost=*/4);
}

TEST(TwoPointRansacTest, IsDeterministicForASeedAndHandlesDegenerateInput) {
  const Correspondences c = Make(kMotion, 200, 40.0, 0.2, 3, 4);
  const auto a = TwoPointRansac(c.f0, c.f1, kMotion.R(), kFocalPx, RelativePoseRansacOptions());
  const auto b = TwoPointRansac(c.f0, c.f1, kMotion.R(), kFocalPx, RelativePoseRansacOptions());
  EXPECT_EQ(a.inliers, b.inliers);
  EXPECT_EQ(a.t_dir_C1, b.t_dir_C1);
  // Two correspondences: nothing can be decided, nothing is rejected.
  const std::vector<Eigen::Vector3d> two0(c.f0.begin(), c.f0.begin() + 2);
  const std::vector<Eigen::Vector3d> two1(c.f1.begin(), c.f1.begin() + 2);
  const auto few = TwoPointRansac(two0, two1, kMotion.R(), kFocalPx, RelativePoseRansacOptions());
  EXPECT_FALSE(few.estimated);
  EXPECT_EQ(few.inliers, (std::vector<uint8_t>{1, 1}));
  // A non-finite bearing is an outlier, never a crash.
  std::vector<Eigen::Vector3d> f1 = c.f1;
  f1[1] = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  const auto with_nan =
      TwoPointRansac(c.f0, f1, kMotion.R(), kFocalPx, RelativePoseRansacOptions());
  EXPECT_EQ(with_nan.inliers[1], 0);
}

TEST(FivePointRansacTest, RejectsPlantedOutliersWithoutARotation) {
  const Correspondences c = Make(kMotion, 500, 40.0, 0.2, /*outlier_every=*/4, /*seed=*/5);
  const auto r = FivePointRansac(c.f0, c.f1, kFocalPx, RelativePoseRansacOptions());
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ExpectSeparated(c, *r, /*max_lost=*/10);
  EXPECT_LT(AngleToLine(r->t_dir_C1, kMotion.t()), 2.0 * kDegToRad);
}

TEST(FivePointRansacTest, ClassifiesWideAngleBearingsLeftOutOfTheFit) {
  const Correspondences c = Make(kMotion, 400, 100.0, 0.2, /*outlier_every=*/5, /*seed=*/6);
  const auto r = FivePointRansac(c.f0, c.f1, kFocalPx, RelativePoseRansacOptions());
  ASSERT_TRUE(r.ok());
  ExpectSeparated(c, *r, /*max_lost=*/8);
}

TEST(EpipolarSineTest, MatchesHandComputedAngles) {
  // t along x, R = I, f0 along z: the epipolar plane is y = 0.
  const Eigen::Vector3d t(1, 0, 0), u(0, 0, 1);
  const double a = 0.01;
  EXPECT_NEAR(EpipolarSine(t, u, Eigen::Vector3d(0.3, 0.0, 1.0).normalized()), 0.0, 1e-15);
  EXPECT_NEAR(EpipolarSine(t, u, Eigen::Vector3d(0.0, std::sin(a), std::cos(a))), std::sin(a),
              1e-15);
  // On the baseline: the angle to u itself.
  EXPECT_NEAR(EpipolarSine(t, t, Eigen::Vector3d(std::cos(a), std::sin(a), 0.0)), std::sin(a),
              1e-15);
}

TEST(RelativePoseRansacOptionsTest, ValidateNamesTheField) {
  RelativePoseRansacOptions options;
  EXPECT_TRUE(options.Validate().ok());
  options.confidence = 1.0;
  EXPECT_EQ(options.Validate().message(),
            "RelativePoseRansacOptions.confidence: expected in (0, 1), got 1");
  options = RelativePoseRansacOptions();
  options.threshold_px = -0.5;
  EXPECT_EQ(options.Validate().message(),
            "RelativePoseRansacOptions.threshold_px: expected in (0, 1000) px, got -0.5");
}

}  // namespace
}  // namespace longmap::features
