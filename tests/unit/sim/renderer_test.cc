// The renderer against the camera model: a world point must land at the pixel Camera::Project
// predicts, for a distorted pinhole and a FOV fisheye, both by ray casting and in the image.

#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "shared/sim/renderer.h"
#include "shared/sim/sensor_model.h"

namespace longmap::sim {
namespace {

// Camera looking along +x of W (x_C = -y_W, y_C = -z_W, z_C = x_W), slightly rotated.
core::SE3 LookAlongX(const Eigen::Vector3d& p_W) {
  Eigen::Matrix3d R;
  R << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  const Eigen::Matrix3d tilt =
      Eigen::AngleAxisd(0.05, Eigen::Vector3d(0.3, 1.0, 0.2).normalized()).toRotationMatrix();
  return core::SE3(tilt * R, p_W);
}

int AddConstantMaterial(World* world, uint8_t albedo) {
  Material m;
  m.texture = world->AddTexture(MipTexture(1, 1, {albedo}));
  return world->AddMaterial(m);
}

// A dark wall at x = 6 m (large enough to fill a fisheye's view) and a small bright square plate
// facing -x, centred at `marker_W` (a plate, not a cube: the sides of a cube seen obliquely would
// shift the centroid).
World MarkerWorld(const Eigen::Vector3d& marker_W, double half_size_m) {
  World world;
  const int dark = AddConstantMaterial(&world, 20);
  const int bright = AddConstantMaterial(&world, 250);
  std::array<int, kNumBoxFaces> dark_faces, bright_faces;
  dark_faces.fill(dark);
  bright_faces.fill(bright);
  world.AddBox(AxisBox{{6.0f, -1000.0f, -1000.0f}, {6.5f, 1000.0f, 1000.0f}}, dark_faces);
  Eigen::Vector3f lo = (marker_W.array() - half_size_m).cast<float>();
  Eigen::Vector3f hi = (marker_W.array() + half_size_m).cast<float>();
  lo.x() = static_cast<float>(marker_W.x());
  hi.x() = static_cast<float>(marker_W.x() + 5e-4);
  world.AddBox(AxisBox{{lo.x(), lo.y(), lo.z()}, {hi.x(), hi.y(), hi.z()}}, bright_faces);
  world.SetGround(-30.0f, dark);
  world.Finalize(1.0f);
  return world;
}

sensors::Camera PinholeRadtan() {
  return *sensors::Camera::Create(
      sensors::CameraModelType::kPinholeRadtan, 752, 480,
      {458.654, 457.296, 367.215, 248.375, -0.28340811, 0.07395907, 0.00019359, 1.76187114e-05});
}

sensors::Camera Fov() {
  return *sensors::Camera::Create(sensors::CameraModelType::kFov, 640, 480,
                                  {260.0, 260.0, 322.0, 236.0, 0.92});
}

RenderOptions NoShadows() {
  RenderOptions o;
  o.cast_shadows = false;
  return o;
}

// Light from the ambient term only, so every face of the marker has the same radiance.
Appearance FlatLight() {
  Appearance a;
  a.sun_irradiance = 0.0;
  a.ambient_irradiance = 1.0;
  return a;
}

// Image centroid of a square plate (normal x_W, half size `half`) by integrating its projection
// over 100 x 100 sub-squares, each weighted by its image area (the Jacobian of the projection).
Eigen::Vector2d ExpectedCentroid(const sensors::Camera& cam, const core::SE3& T_W_C,
                                 const Eigen::Vector3d& centre_W, double half) {
  const core::SE3 T_C_W = T_W_C.Inverse();
  auto project = [&](double a, double b) {
    Eigen::Vector2d uv;
    LONGMAP_CHECK(cam.Project(T_C_W * (centre_W + Eigen::Vector3d(0.0, a, b)), &uv),
                  "behind camera");
    return uv;
  };
  constexpr int kN = 100;
  const double step = 2.0 * half / kN;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  double area = 0.0;
  for (int j = 0; j < kN; ++j) {
    for (int i = 0; i < kN; ++i) {
      const double a = -half + (i + 0.5) * step, b = -half + (j + 0.5) * step;
      const Eigen::Vector2d du = project(a + 0.5 * step, b) - project(a - 0.5 * step, b);
      const Eigen::Vector2d dv = project(a, b + 0.5 * step) - project(a, b - 0.5 * step);
      const double w = std::abs(du.x() * dv.y() - du.y() * dv.x());
      sum += w * project(a, b);
      area += w;
    }
  }
  return sum / area;
}

class RendererProjectionTest : public ::testing::TestWithParam<int> {
 protected:
  sensors::Camera camera() const { return GetParam() == 0 ? PinholeRadtan() : Fov(); }
};

TEST_P(RendererProjectionTest, PixelCentreRayHitsTheSurfacePointThatProjectsBack) {
  const World world = MarkerWorld(Eigen::Vector3d(5.0, 0.0, 0.0), 0.01);  // wall at 6 m
  Renderer renderer(&world, NoShadows());
  const sensors::Camera cam = camera();
  const core::SE3 T_W_C = LookAlongX(Eigen::Vector3d(0.3, 0.2, -0.1));
  int checked = 0;
  for (int y = 5; y < cam.height(); y += 47) {
    for (int x = 5; x < cam.width(); x += 53) {
      Eigen::Vector3d b_C;
      ASSERT_TRUE(cam.Unproject(Eigen::Vector2d(x, y), &b_C));
      const Eigen::Vector3d d_W = T_W_C.R() * b_C;
      const float o[3] = {static_cast<float>(T_W_C.t().x()), static_cast<float>(T_W_C.t().y()),
                          static_cast<float>(T_W_C.t().z())};
      const float d[3] = {static_cast<float>(d_W.x()), static_cast<float>(d_W.y()),
                          static_cast<float>(d_W.z())};
      const RayHit hit = world.Intersect(o, d, 0.0f, 1000.0f);
      ASSERT_NE(hit.object, RayHit::kSky);
      const Eigen::Vector3d p_W = T_W_C.t() + static_cast<double>(hit.t) * d_W;
      Eigen::Vector2d uv;
      ASSERT_TRUE(cam.Project(T_W_C.Inverse() * p_W, &uv));
      // Float ray casting over ~6 m: well below a thousandth of a pixel.
      EXPECT_LT((uv - Eigen::Vector2d(x, y)).norm(), 2e-3) << x << ", " << y;
      ++checked;
    }
  }
  EXPECT_GT(checked, 50);
}

TEST_P(RendererProjectionTest, RenderedMarkerCentroidIsAtTheProjectedPoint) {
  const sensors::Camera cam = camera();
  const core::SE3 T_W_C = LookAlongX(Eigen::Vector3d(0.0, 0.0, 0.0));
  // Markers across the image, including the strongly distorted corners.
  const std::vector<Eigen::Vector2d> targets = {{0.5, 0.5}, {0.15, 0.2}, {0.85, 0.8}, {0.2, 0.85}};
  for (const Eigen::Vector2d& target : targets) {
    Eigen::Vector3d b_C;
    ASSERT_TRUE(
        cam.Unproject(Eigen::Vector2d(target.x() * cam.width(), target.y() * cam.height()), &b_C));
    // The plate's centre, at x = 3 m on the ray of the target pixel.
    const Eigen::Vector3d d_W = T_W_C.R() * b_C;
    const double half = 0.025;
    const Eigen::Vector3d face_centre_W = T_W_C.t() + (3.0 / d_W.x()) * d_W;
    const World world = MarkerWorld(face_centre_W, half);
    Renderer renderer(&world, NoShadows());
    renderer.AddCamera(cam);
    RadianceImage image;
    renderer.Render(0, T_W_C, FlatLight(), nullptr, &image);

    // Where the plate's image centroid must be: the image-area-weighted mean of the projections
    // of plate points (distortion and perspective move it off the centre's projection by up to
    // a tenth of a pixel in the corners, so the centre's projection alone is not the truth).
    const Eigen::Vector2d expected = ExpectedCentroid(cam, T_W_C, face_centre_W, half);
    // Intensity-weighted centroid of the marker above the wall's radiance, in a window.
    const int cx = static_cast<int>(std::lround(expected.x())),
              cy = static_cast<int>(std::lround(expected.y()));
    const float background = image.radiance[static_cast<size_t>(cy - 12) * image.width + (cx - 12)];
    double sum = 0.0, sx = 0.0, sy = 0.0;
    for (int y = cy - 12; y <= cy + 12; ++y) {
      for (int x = cx - 12; x <= cx + 12; ++x) {
        const double w =
            std::max(0.0f, image.radiance[static_cast<size_t>(y) * image.width + x] - background);
        sum += w;
        sx += w * x;
        sy += w * y;
      }
    }
    ASSERT_GT(sum, 0.0) << "marker not visible at " << expected.transpose();
    const Eigen::Vector2d centroid(sx / sum, sy / sum);
    // Edge pixels integrate their coverage from 4 rotated-grid samples (quantized to quarters):
    // on a plate of 5-8 px that leaves up to ~0.1 px, the most in the compressed fisheye
    // corners; the exact geometry is the previous test's.
    EXPECT_LT((centroid - expected).norm(), /*max_centroid_error_px=*/0.15)
        << "expected " << expected.transpose() << " got " << centroid.transpose();
  }
}

INSTANTIATE_TEST_SUITE_P(Models, RendererProjectionTest, ::testing::Values(0, 1),
                         [](const ::testing::TestParamInfo<int>& info) {
                           return info.param == 0 ? std::string("PinholeRadtan")
                                                  : std::string("Fov");
                         });

TEST(RendererTest, SameFrameForAnyThreadCountAndRepeatedCalls) {
  const World world = MarkerWorld(Eigen::Vector3d(4.0, 0.3, 0.1), 0.2);
  RenderOptions one = NoShadows();
  one.num_threads = 1;
  RenderOptions two = NoShadows();
  two.num_threads = 2;
  Renderer r1(&world, one), r2(&world, two);
  r1.AddCamera(PinholeRadtan());
  r2.AddCamera(PinholeRadtan());
  RadianceImage a, b, c;
  const core::SE3 T_W_C = LookAlongX(Eigen::Vector3d::Zero());
  r1.Render(0, T_W_C, FlatLight(), nullptr, &a);
  r2.Render(0, T_W_C, FlatLight(), nullptr, &b);
  r2.Render(0, T_W_C, FlatLight(), nullptr, &c);
  EXPECT_EQ(a.radiance, b.radiance);
  EXPECT_EQ(b.radiance, c.radiance);
  SensorOptions sensor;
  const cv::Mat da = Develop(a, 1.0, FlatLight(), sensor, 42);
  const cv::Mat db = Develop(b, 1.0, FlatLight(), sensor, 42);
  const cv::Mat dc = Develop(b, 1.0, FlatLight(), sensor, 43);
  EXPECT_EQ(cv::norm(da, db, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(da, dc, cv::NORM_L1), 0.0) << "another noise key gives other noise";
}

TEST(SensorModelTest, NoiseHasTheConfiguredSigma) {
  RadianceImage flat;
  flat.width = 400;
  flat.height = 300;
  flat.radiance.assign(static_cast<size_t>(flat.width) * flat.height, 0.5f);
  SensorOptions sensor;
  sensor.vignetting = 0.0;
  sensor.response_gamma = 1.0;
  const cv::Mat image = Develop(flat, 1.0, Appearance{}, sensor, 7);
  cv::Scalar mean, stddev;
  cv::meanStdDev(image, mean, stddev);
  EXPECT_NEAR(mean[0], 127.5, 0.2);
  // sigma^2 = read^2 + shot * DN, plus the quantization's 1/12.
  const double expected = std::sqrt(sensor.read_noise_dn * sensor.read_noise_dn +
                                    sensor.shot_noise_var_per_dn * 127.5 + 1.0 / 12.0);
  EXPECT_NEAR(stddev[0], expected, 0.05 * expected);
}

TEST(SensorModelTest, AutoExposureConvergesToTheTarget) {
  SensorOptions sensor;
  AutoExposure ae(sensor);
  EXPECT_NEAR(ae.Update(0.2) * 0.2, sensor.target_mean, 1e-12) << "first frame exposed exactly";
  // The scene gets twice as bright: the exposure follows with a lag, then settles.
  const double first = ae.Update(0.4);
  EXPECT_GT(first * 0.4, sensor.target_mean);
  for (int k = 0; k < 60; ++k) ae.Update(0.4);
  EXPECT_NEAR(ae.exposure() * 0.4, sensor.target_mean, 1e-6);
}

}  // namespace
}  // namespace longmap::sim
