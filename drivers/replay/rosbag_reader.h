#pragma once

// The part of ROS1-bag replay that touches ROS: rosbag::Bag, its index and the sensor_msgs
// decoding, behind a header free of ROS types. The generated ROS1 message headers use
// std::allocator<void>::rebind, which C++20 removed, so rosbag_reader.cc is compiled as C++17
// (drivers/replay/CMakeLists.txt) and this header must stay valid C++17: it includes nothing of
// longmap but core's status and time (RosbagReplayData, rosbag_replay_data.h, builds on it).

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "shared/core/status.h"
#include "shared/core/time.h"

namespace longmap::drivers::replay {

struct BagImuMessage {
  core::TimeNs t_ns = 0;
  std::array<double, 3> accel_mps2{};  // linear_acceleration
  std::array<double, 3> gyro_radps{};  // angular_velocity
};

struct BagImage {
  core::TimeNs t_ns = 0;
  int width = 0;
  int height = 0;
  std::vector<uint8_t> gray;  // width * height, 8 bit
};

struct RosbagCounters {
  uint64_t imu_messages = 0;
  uint64_t imu_out_of_order = 0;  // dropped: not after the previous sample once sorted by time
  uint64_t bag_time_stamps = 0;   // IMU messages whose header stamp was zero (bag time used)
};

class RosbagReader {
 public:
  // Opens the bag, checks that every topic exists with the right type (sensor_msgs/Image,
  // sensor_msgs/Imu), indexes the image messages and decodes every IMU message (sorted by time,
  // non-increasing times dropped and counted). Errors name the bag and the topic.
  static core::Expected<std::unique_ptr<RosbagReader>> Open(
      const std::string& path, const std::vector<std::string>& image_topics,
      const std::string& imu_topic);
  ~RosbagReader();

  const std::string& path() const;
  size_t num_frames(size_t camera_index) const;
  const std::vector<BagImuMessage>& imu() const;
  const RosbagCounters& counters() const;
  // Reads and decodes image message `frame_index` of image topic `camera_index`: mono8 / 8UC1
  // as is, mono16 / 16UC1 reduced to the high byte (value / 256, as io::LoadGrayImage does).
  // Not thread-safe (one file position): one reading thread.
  core::Expected<BagImage> ReadImage(size_t camera_index, size_t frame_index);

  struct Impl;

 private:
  explicit RosbagReader(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace longmap::drivers::replay
