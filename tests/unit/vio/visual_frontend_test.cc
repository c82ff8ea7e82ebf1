// VisualFrontend: the gyro rotation it integrates (against the closed form of a constant rate),
// and its tracks and stereo matches on a textured plane seen by a calibrated stereo pair (against
// the exact pixel transfer through the plane).

#include <gtest/gtest.h>

#include <cmath>
#include <deque>
#include <unordered_map>

#include "shared/core/so3.h"
#include "shared/vio/visual_frontend.h"
#include "tests/unit/features/textured_scene.h"

namespace longmap::vio {
namespace {

namespace ft = features::testing;

std::deque<sensors::ImuSample> ConstantRate(const Eigen::Vector3d& gyro_radps, core::TimeNs t0_ns,
                                            core::TimeNs t1_ns, core::TimeNs dt_ns) {
  std::deque<sensors::ImuSample> samples;
  for (core::TimeNs t = t0_ns; t <= t1_ns; t += dt_ns) {
    sensors::ImuSample s;
    s.t_ns = t;
    s.gyro_radps = gyro_radps;
    s.accel_mps2 = Eigen::Vector3d(0, 0, 9.81);
    samples.push_back(s);
  }
  return samples;
}

TEST(IntegrateGyroRotationTest, ConstantRateMinusBiasGivesTheClosedFormRotation) {
  const Eigen::Vector3d w(0.3, -0.2, 0.5);     // rad/s, true rate
  const Eigen::Vector3d bias(0.01, 0.02, -0.01);  // rad/s, in every sample
  const auto samples = ConstantRate(w + bias, 0, 200'000'000, 5'000'000);
  // Over [17 ms, 67 ms]: starts and ends between samples.
  const Eigen::Matrix3d R = IntegrateGyroRotation(samples, 17'000'000, 67'000'000, bias);
  const Eigen::Matrix3d expected = core::ExpSO3(w * 0.05).toRotationMatrix();
  EXPECT_LT((R - expected).norm(), 1e-12);
  // Without the bias correction the rotation is off by |bias| * 50 ms.
  const Eigen::Matrix3d raw =
      IntegrateGyroRotation(samples, 17'000'000, 67'000'000, Eigen::Vector3d::Zero());
  EXPECT_NEAR(core::LogSO3(Eigen::Quaterniond(expected.transpose() * raw)).norm(),
              bias.norm() * 0.05, 1e-6);
  EXPECT_TRUE(IntegrateGyroRotation(samples, 67'000'000, 17'000'000, bias).isIdentity());
  EXPECT_TRUE(IntegrateGyroRotation({}, 0, 50'000'000, bias).isIdentity());
}

class VisualFrontendTest : public ::testing::Test {
 protected:
  void SetUp() override {
    plane_.texture = ft::MakeTexture(1024, 1024, 3);
    plane_.depth_m = 3.0;
    plane_.texels_per_m = 150;
    const sensors::Camera camera = ft::PinholeCamera(640, 480, 450.0);
    rig_.label = "stereo";
    // The body is camera 0; camera 1 sits 0.11 m to its right (x_C).
    rig_.cameras.push_back({"cam0", camera, core::SE3(), 20.0});
    rig_.cameras.push_back(
        {"cam1", camera, core::SE3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.11, 0, 0)),
         20.0});
  }

  std::vector<cv::Mat> Render(const core::SE3& T_W_I) const {
    return {ft::RenderPlane(plane_, rig_.cameras[0].camera, T_W_I * rig_.cameras[0].T_I_C),
            ft::RenderPlane(plane_, rig_.cameras[1].camera, T_W_I * rig_.cameras[1].T_I_C)};
  }

  ft::TexturedPlane plane_;
  sensors::Rig rig_;
};

TEST_F(VisualFrontendTest, TracksAndStereoMatchesLandWhereThePlaneSendsThem) {
  auto frontend = VisualFrontend::Create(rig_, VisualFrontendOptions{});
  ASSERT_TRUE(frontend.ok()) << frontend.status().ToString();
  VisualFrontend& f = **frontend;
  // Frame 1: the body turned about y_C at 0.4 rad/s for 50 ms and moved 2 cm along x.
  const Eigen::Vector3d w(0.0, 0.4, 0.0);
  const core::TimeNs t0 = 1'000'000'000, t1 = t0 + 50'000'000;
  for (const auto& s : ConstantRate(w, t0 - 20'000'000, t1, 5'000'000)) f.AddImu(s);
  const core::SE3 T_W_I0;
  const core::SE3 T_W_I1(core::ExpSO3(w * 0.05), Eigen::Vector3d(0.02, 0, 0));

  auto frame0 = f.Process(t0, Render(T_W_I0));
  ASSERT_TRUE(frame0.ok()) << frame0.status().ToString();
  ASSERT_EQ(frame0->cameras.size(), 2u);
  EXPECT_GT(frame0->cameras[0].size(), 500u);
  EXPECT_GT(frame0->cameras[1].size(), 0.8 * frame0->cameras[0].size());
  std::unordered_map<uint64_t, Eigen::Vector2d> uv0;
  for (const FeatureObservation& o : frame0->cameras[0]) uv0[o.track_id] = o.uv_px;
  // Stereo: the right pixel of every match is where the plane sends its left pixel.
  const double max_error_px = 0.3;
  int stereo_checked = 0;
  for (const FeatureObservation& o : frame0->cameras[1]) {
    ASSERT_TRUE(uv0.count(o.track_id));  // a stereo match carries its left track's id
    Eigen::Vector2d expected;
    ASSERT_TRUE(ft::TransferPixel(plane_, rig_.cameras[0].camera, T_W_I0 * rig_.cameras[0].T_I_C,
                                  uv0[o.track_id], rig_.cameras[1].camera,
                                  T_W_I0 * rig_.cameras[1].T_I_C, &expected));
    EXPECT_LT((o.uv_px - expected).norm(), max_error_px);
    ++stereo_checked;
  }
  EXPECT_EQ(stereo_checked, f.stats().num_stereo_matches);
  EXPECT_EQ(f.right().size(), frame0->cameras[1].size());

  auto frame1 = f.Process(t1, Render(T_W_I1));
  ASSERT_TRUE(frame1.ok()) << frame1.status().ToString();
  EXPECT_EQ(f.stats().tracking.rejection, features::OutlierRejection::kTwoPoint);
  int tracked = 0;
  for (const FeatureObservation& o : frame1->cameras[0]) {
    const auto it = uv0.find(o.track_id);
    if (it == uv0.end()) continue;  // a new track
    Eigen::Vector2d expected;
    ASSERT_TRUE(ft::TransferPixel(plane_, rig_.cameras[0].camera, T_W_I0, it->second,
                                  rig_.cameras[0].camera, T_W_I1, &expected));
    EXPECT_LT((o.uv_px - expected).norm(), max_error_px);
    ++tracked;
  }
  EXPECT_GT(tracked, 0.8 * frame0->cameras[0].size());

  // Frame 1's stereo search starts at frame 0's disparity for every track matched there; the
  // seeds are a pixel or so off (the plane came 2 cm closer along x, the view turned), so few
  // fall back to the depth prior, and the matches land where the plane sends them.
  std::unordered_map<uint64_t, Eigen::Vector2d> uv1;
  for (const FeatureObservation& o : frame1->cameras[0]) uv1[o.track_id] = o.uv_px;
  int expected_seeded = 0;
  for (const FeatureObservation& o : frame0->cameras[1]) expected_seeded += uv1.count(o.track_id);
  EXPECT_EQ(f.stats().num_stereo_seeded, expected_seeded);
  EXPECT_GT(expected_seeded, 0.7 * frame1->cameras[0].size());
  EXPECT_LT(f.stats().num_stereo_seed_fallbacks, 0.05 * expected_seeded);
  EXPECT_GT(frame1->cameras[1].size(), 0.8 * frame1->cameras[0].size());
  for (const FeatureObservation& o : frame1->cameras[1]) {
    Eigen::Vector2d expected;
    ASSERT_TRUE(ft::TransferPixel(plane_, rig_.cameras[0].camera, T_W_I1 * rig_.cameras[0].T_I_C,
                                  uv1[o.track_id], rig_.cameras[1].camera,
                                  T_W_I1 * rig_.cameras[1].T_I_C, &expected));
    EXPECT_LT((o.uv_px - expected).norm(), max_error_px);
  }
}

TEST_F(VisualFrontendTest, RejectsMissingImagesAndTimeGoingBackwards) {
  auto frontend = VisualFrontend::Create(rig_, VisualFrontendOptions{});
  ASSERT_TRUE(frontend.ok());
  const std::vector<cv::Mat> images = Render(core::SE3());
  auto one = (*frontend)->Process(10, {images[0]});
  ASSERT_FALSE(one.ok());
  EXPECT_EQ(one.status().message(), "VisualFrontend::Process: t_ns=10: 1 images, need 2");
  ASSERT_TRUE((*frontend)->Process(10, images).ok());
  auto again = (*frontend)->Process(10, images);
  ASSERT_FALSE(again.ok());
  EXPECT_EQ(again.status().message(),
            "VisualFrontend::Process: t_ns=10 is not after the previous frame's 10");
}

TEST_F(VisualFrontendTest, OnAOneCameraRigItReadsCameraZeroOnly) {
  // Mono on a stereo rig: vio::Odometry hands the front end the rig's camera 0 alone.
  sensors::Rig mono = rig_;
  mono.cameras.pop_back();
  auto frontend = VisualFrontend::Create(mono, VisualFrontendOptions{});
  ASSERT_TRUE(frontend.ok());
  EXPECT_FALSE((*frontend)->stereo());
  auto frame = (*frontend)->Process(10, {Render(core::SE3())[0]});
  ASSERT_TRUE(frame.ok()) << frame.status().ToString();
  ASSERT_EQ(frame->cameras.size(), 1u);
  EXPECT_GT(frame->cameras[0].size(), 500u);
}

}  // namespace
}  // namespace longmap::vio
