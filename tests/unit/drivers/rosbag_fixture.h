#pragma once

// Writes ROS1 bags for the tests with librosbag-storage. ROS-free and valid C++17, because
// rosbag_fixture.cc includes the ROS1 message headers and is compiled as C++17 (see
// drivers/replay/rosbag_reader.h for why).

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace longmap::drivers::replay::testing {

struct BagImageSpec {
  std::string topic;
  int64_t header_ns = 0;  // header.stamp (0 leaves it unset)
  int64_t bag_ns = 0;     // the time the message is recorded under
  uint32_t width = 0;
  uint32_t height = 0;
  std::string encoding = "mono8";
  bool is_bigendian = false;
  uint32_t step = 0;
  std::vector<uint8_t> data;
};

struct BagImuSpec {
  std::string topic = "/imu0";
  int64_t header_ns = 0;
  int64_t bag_ns = 0;
  std::array<double, 3> accel{};
  std::array<double, 3> gyro{};
};

// Writes the messages in the order given (images first, then IMU messages). Returns "" or the
// exception's message.
std::string WriteTestBag(const std::string& path, const std::vector<BagImageSpec>& images,
                         const std::vector<BagImuSpec>& imu);

}  // namespace longmap::drivers::replay::testing
