// Compiled as C++17: the ROS1 message headers do not build as C++20.

#include "tests/unit/drivers/rosbag_fixture.h"

#include <exception>

#include <rosbag/bag.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>

namespace longmap::drivers::replay::testing {
namespace {

ros::Time RosTime(int64_t t_ns) {
  ros::Time t;
  t.fromNSec(static_cast<uint64_t>(t_ns));
  return t;
}

}  // namespace

std::string WriteTestBag(const std::string& path, const std::vector<BagImageSpec>& images,
                         const std::vector<BagImuSpec>& imu) {
  try {
    rosbag::Bag bag(path, rosbag::bagmode::Write);
    for (const BagImageSpec& spec : images) {
      sensor_msgs::Image msg;
      msg.header.stamp = RosTime(spec.header_ns);
      msg.header.frame_id = "cam";
      msg.width = spec.width;
      msg.height = spec.height;
      msg.encoding = spec.encoding;
      msg.is_bigendian = spec.is_bigendian ? 1 : 0;
      msg.step = spec.step;
      msg.data = spec.data;
      bag.write(spec.topic, RosTime(spec.bag_ns), msg);
    }
    for (const BagImuSpec& spec : imu) {
      sensor_msgs::Imu msg;
      msg.header.stamp = RosTime(spec.header_ns);
      msg.header.frame_id = "imu";
      msg.linear_acceleration.x = spec.accel[0];
      msg.linear_acceleration.y = spec.accel[1];
      msg.linear_acceleration.z = spec.accel[2];
      msg.angular_velocity.x = spec.gyro[0];
      msg.angular_velocity.y = spec.gyro[1];
      msg.angular_velocity.z = spec.gyro[2];
      bag.write(spec.topic, RosTime(spec.bag_ns), msg);
    }
    bag.close();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

}  // namespace longmap::drivers::replay::testing
