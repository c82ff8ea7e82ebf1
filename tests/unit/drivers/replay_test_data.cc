#include "tests/unit/drivers/replay_test_data.h"

#include <algorithm>
#include <tuple>

#include "shared/io/asl_dataset_writer.h"

namespace longmap::drivers::replay::testing {

TestSession MakeSession(core::TimeNs t0_ns, bool sixteen_bit, double duration_s) {
  TestSession session;
  session.rig.label = "test";
  for (int c = 0; c < 2; ++c) {
    const core::Expected<sensors::Camera> camera = sensors::Camera::Create(
        sensors::CameraModelType::kPinholeRadtan, 32, 24, {30.0, 30.0, 15.5, 11.5, 0, 0, 0, 0});
    LONGMAP_CHECK(camera.ok(), camera.status().ToString());
    session.rig.cameras.push_back(sensors::RigCamera{
        "cam" + std::to_string(c), *camera,
        core::SE3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.05 * c, 0, 0)), 20.0});
  }
  const core::TimeNs imu_period_ns = 5'000'000;
  const core::TimeNs frame_period_ns = 50'000'000;
  const int num_imu = static_cast<int>(duration_s * 200.0);
  for (int i = 0; i < num_imu; ++i) {
    sensors::ImuSample s;
    s.t_ns = t0_ns + i * imu_period_ns;
    s.accel_mps2 = {0.001 * i, -9.81 + 0.5 * i, 0.25};
    s.gyro_radps = {0.01, -0.002 * i, 1.0 / (i + 1)};
    session.imu.push_back(s);
  }
  session.frames.resize(2);
  const int num_frames = static_cast<int>(duration_s * 20.0);
  for (int c = 0; c < 2; ++c) {
    for (int k = 0; k < num_frames; ++k) {
      TestFrame f;
      f.camera = c;
      f.index = static_cast<size_t>(k);
      f.t_ns = t0_ns + 1'000'000 + k * frame_period_ns;
      f.image = cv::Mat(24, 32, sixteen_bit ? CV_16UC1 : CV_8UC1);
      for (int y = 0; y < 24; ++y) {
        for (int x = 0; x < 32; ++x) {
          const int v = (x * 7 + y * 3 + k * 11 + c * 101) % 256;
          if (sixteen_bit) {
            f.image.at<uint16_t>(y, x) = static_cast<uint16_t>(v * 256 + (x + y) % 256);
          } else {
            f.image.at<uint8_t>(y, x) = static_cast<uint8_t>(v);
          }
        }
      }
      session.frames[c].push_back(std::move(f));
    }
  }
  return session;
}

core::Status WriteAslSession(const std::string& root, const TestSession& session) {
  LONGMAP_ASSIGN_OR_RETURN(io::AslDatasetWriter writer,
                           io::AslDatasetWriter::Create(root, session.rig));
  for (const sensors::ImuSample& s : session.imu) LONGMAP_RETURN_IF_ERROR(writer.AddImu(s));
  for (const std::vector<TestFrame>& frames : session.frames) {
    for (const TestFrame& f : frames) {
      LONGMAP_RETURN_IF_ERROR(writer.AddImage(static_cast<size_t>(f.camera), f.t_ns, f.image));
    }
  }
  return writer.Finish();
}

std::vector<Delivered> ExpectedStream(const TestSession& session) {
  struct Keyed {
    std::tuple<core::TimeNs, int, int> key;  // time, 0 = IMU / 1 = camera, camera index
    Delivered item;
  };
  std::vector<Keyed> all;
  for (const sensors::ImuSample& s : session.imu) {
    Delivered d;
    d.t_ns = s.t_ns;
    d.accel_mps2 = s.accel_mps2;
    d.gyro_radps = s.gyro_radps;
    all.push_back({{s.t_ns, 0, 0}, d});
  }
  for (const std::vector<TestFrame>& frames : session.frames) {
    for (const TestFrame& f : frames) {
      Delivered d;
      d.is_frame = true;
      d.camera = f.camera;
      d.sequence = f.index;
      d.t_ns = f.t_ns;
      d.width = f.image.cols;
      d.height = f.image.rows;
      for (int y = 0; y < f.image.rows; ++y) {
        for (int x = 0; x < f.image.cols; ++x) {
          d.pixels.push_back(f.image.depth() == CV_16U
                                 ? static_cast<uint8_t>(f.image.at<uint16_t>(y, x) >> 8)
                                 : f.image.at<uint8_t>(y, x));
        }
      }
      all.push_back({{f.t_ns, 1, f.camera}, d});
    }
  }
  std::stable_sort(all.begin(), all.end(),
                   [](const Keyed& a, const Keyed& b) { return a.key < b.key; });
  std::vector<Delivered> out;
  for (Keyed& k : all) out.push_back(std::move(k.item));
  return out;
}

}  // namespace longmap::drivers::replay::testing

namespace longmap::drivers::replay::testing {

void CollectingSink::OnCameraFrame(CameraFrame&& frame) {
  Delivered d;
  d.is_frame = true;
  d.camera = frame.camera_index;
  d.sequence = frame.sequence;
  d.t_ns = frame.t_ns;
  d.width = frame.width;
  d.height = frame.height;
  for (int y = 0; y < frame.height; ++y) {
    for (int x = 0; x < frame.width; ++x) d.pixels.push_back(frame.At(x, y));
  }
  Add(std::move(d));
}

void CollectingSink::OnImu(const ImuMeasurement& measurement) {
  Delivered d;
  d.t_ns = measurement.t_ns;
  d.accel_mps2 = measurement.accel_mps2;
  d.gyro_radps = measurement.gyro_radps;
  Add(std::move(d));
}

void CollectingSink::OnHealthChange(const std::string& stream, StreamHealth health) {
  std::lock_guard<std::mutex> lock(mutex_);
  health_changes_.emplace_back(stream, health);
}

void CollectingSink::Add(Delivered item) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    items_.push_back(item);
  }
  if (on_item) on_item(item);
}

std::vector<Delivered> CollectingSink::items() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return items_;
}

size_t CollectingSink::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return items_.size();
}

std::vector<std::pair<std::string, StreamHealth>> CollectingSink::health_changes() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return health_changes_;
}

}  // namespace longmap::drivers::replay::testing
