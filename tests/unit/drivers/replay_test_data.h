#pragma once

// A small recorded session known exactly, for the replay tests: two 32x24 cameras at 20 Hz and
// an IMU at 200 Hz over 0.5 s, with images and IMU values that encode their own index, so a
// replayed stream can be checked item by item. Written as an ASL folder with io::AslDatasetWriter.

#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "drivers/sensor_source.h"
#include "shared/core/status.h"
#include "shared/sensors/imu.h"
#include "shared/sensors/rig.h"

namespace longmap::drivers::replay::testing {

struct TestFrame {
  int camera = 0;
  size_t index = 0;
  core::TimeNs t_ns = 0;
  cv::Mat image;  // CV_8UC1, or CV_16UC1 for a 16-bit session
};

struct TestSession {
  sensors::Rig rig;
  std::vector<sensors::ImuSample> imu;
  std::vector<std::vector<TestFrame>> frames;  // per camera
};

// t0_ns: time of the first IMU sample; frames start at t0 + 1 ms (cam1 at the same times as
// cam0, to exercise ties). All times are multiples of 20 ns, so dividing by rate 20 is exact.
TestSession MakeSession(core::TimeNs t0_ns = 1'403'636'579'763'555'580, bool sixteen_bit = false,
                        double duration_s = 0.5);

core::Status WriteAslSession(const std::string& root, const TestSession& session);

// One delivered datum, as a sink saw it.
struct Delivered {
  bool is_frame = false;
  int camera = -1;
  uint64_t sequence = 0;
  core::TimeNs t_ns = 0;
  std::vector<uint8_t> pixels;  // frames: width * height, tightly packed
  int width = 0;
  int height = 0;
  Eigen::Vector3d accel_mps2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_radps = Eigen::Vector3d::Zero();

  bool operator==(const Delivered& other) const = default;
};

// The session as a replay must deliver it: merged by (time, IMU before cameras, camera index),
// images reduced to 8 bit like io::LoadGrayImage.
std::vector<Delivered> ExpectedStream(const TestSession& session);

}  // namespace longmap::drivers::replay::testing

namespace longmap::drivers::replay::testing {

// Records everything it is given (thread-safe); `on_item` runs on the source's thread after
// each datum is recorded.
class CollectingSink : public SensorSink {
 public:
  void OnCameraFrame(CameraFrame&& frame) override;
  void OnImu(const ImuMeasurement& measurement) override;
  void OnHealthChange(const std::string& stream, StreamHealth health) override;

  std::vector<Delivered> items() const;
  size_t size() const;
  std::vector<std::pair<std::string, StreamHealth>> health_changes() const;

  std::function<void(const Delivered&)> on_item;

 private:
  void Add(Delivered item);
  mutable std::mutex mutex_;
  std::vector<Delivered> items_;
  std::vector<std::pair<std::string, StreamHealth>> health_changes_;
};

}  // namespace longmap::drivers::replay::testing
