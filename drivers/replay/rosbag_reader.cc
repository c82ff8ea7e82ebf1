// Compiled as C++17 (see the header): the ROS1 message headers do not build as C++20.

#include "drivers/replay/rosbag_reader.h"

#include <algorithm>
#include <exception>
#include <map>
#include <utility>

#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>

namespace longmap::drivers::replay {
namespace {

constexpr char kImageType[] = "sensor_msgs/Image";
constexpr char kImuType[] = "sensor_msgs/Imu";

core::TimeNs StampNs(const ros::Time& header_stamp, const ros::Time& bag_time, uint64_t* fallbacks) {
  if (header_stamp.isZero()) {
    ++*fallbacks;
    return static_cast<core::TimeNs>(bag_time.toNSec());
  }
  return static_cast<core::TimeNs>(header_stamp.toNSec());
}

std::string TopicList(const std::map<std::string, std::string>& types) {
  std::string out;
  for (const auto& [topic, type] : types) {
    if (!out.empty()) out += ", ";
    out += topic + " [" + type + "]";
  }
  return out.empty() ? "none" : out;
}

}  // namespace

struct RosbagReader::Impl {
  std::string path;
  std::vector<std::string> image_topics;
  std::string imu_topic;
  rosbag::Bag bag;
  std::vector<std::vector<rosbag::MessageInstance>> frames;  // per camera, bag-time order
  std::vector<BagImuMessage> imu;
  RosbagCounters counters;

  std::string Where(size_t camera_index, size_t frame_index) const {
    return path + ": topic '" + image_topics[camera_index] + "' message " +
           std::to_string(frame_index);
  }
  core::Expected<BagImage> Decode(size_t camera_index, size_t frame_index);
};

core::Expected<std::unique_ptr<RosbagReader>> RosbagReader::Open(
    const std::string& path, const std::vector<std::string>& image_topics,
    const std::string& imu_topic) {
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  impl->image_topics = image_topics;
  impl->imu_topic = imu_topic;
  try {
    impl->bag.open(path, rosbag::bagmode::Read);
  } catch (const std::exception& e) {
    return core::IoError(path + ": cannot read the ROS1 bag: " + e.what());
  }
  try {
    std::map<std::string, std::string> types;  // topic -> datatype
    {
      rosbag::View all(impl->bag);
      for (const rosbag::ConnectionInfo* connection : all.getConnections()) {
        types[connection->topic] = connection->datatype;
      }
    }
    auto check = [&](const std::string& topic, const char* type) -> core::Status {
      const auto it = types.find(topic);
      if (it == types.end()) {
        return core::NotFound(path + ": topic '" + topic + "' is not in the bag (topics: " +
                              TopicList(types) + ")");
      }
      if (it->second != type) {
        return core::InvalidArgument(path + ": topic '" + topic + "' has type " + it->second +
                                     ", expected " + type);
      }
      return {};
    };
    for (const std::string& topic : image_topics) LONGMAP_RETURN_IF_ERROR(check(topic, kImageType));
    LONGMAP_RETURN_IF_ERROR(check(imu_topic, kImuType));

    // The index only: a MessageInstance points into the bag's index and reads nothing until it
    // is instantiated.
    for (const std::string& topic : image_topics) {
      std::vector<rosbag::MessageInstance> frames;
      rosbag::View view(impl->bag, rosbag::TopicQuery(topic));
      for (const rosbag::MessageInstance& m : view) frames.push_back(m);
      impl->frames.push_back(std::move(frames));
    }
    std::vector<BagImuMessage> imu;
    rosbag::View view(impl->bag, rosbag::TopicQuery(imu_topic));
    for (const rosbag::MessageInstance& m : view) {
      const sensor_msgs::Imu::ConstPtr msg = m.instantiate<sensor_msgs::Imu>();
      if (!msg) {
        return core::Corrupt(path + ": topic '" + imu_topic + "' message " +
                             std::to_string(imu.size()) + " does not decode as sensor_msgs/Imu");
      }
      BagImuMessage sample;
      sample.t_ns = StampNs(msg->header.stamp, m.getTime(), &impl->counters.bag_time_stamps);
      sample.accel_mps2 = {msg->linear_acceleration.x, msg->linear_acceleration.y,
                           msg->linear_acceleration.z};
      sample.gyro_radps = {msg->angular_velocity.x, msg->angular_velocity.y,
                           msg->angular_velocity.z};
      imu.push_back(sample);
    }
    impl->counters.imu_messages = imu.size();
    // Bag order is arrival order; replay needs sensor-time order.
    std::stable_sort(imu.begin(), imu.end(), [](const BagImuMessage& a, const BagImuMessage& b) {
      return a.t_ns < b.t_ns;
    });
    for (const BagImuMessage& sample : imu) {
      if (!impl->imu.empty() && sample.t_ns <= impl->imu.back().t_ns) {
        ++impl->counters.imu_out_of_order;
        continue;
      }
      impl->imu.push_back(sample);
    }
  } catch (const std::exception& e) {
    return core::IoError(path + ": cannot read the ROS1 bag: " + e.what());
  }
  return std::unique_ptr<RosbagReader>(new RosbagReader(std::move(impl)));
}

core::Expected<BagImage> RosbagReader::Impl::Decode(size_t camera_index, size_t frame_index) {
  const rosbag::MessageInstance& m = frames[camera_index][frame_index];
  const sensor_msgs::Image::ConstPtr msg = m.instantiate<sensor_msgs::Image>();
  if (!msg) return core::Corrupt(Where(camera_index, frame_index) + ": not a sensor_msgs/Image");
  size_t bytes_per_pixel = 0;
  if (msg->encoding == "mono8" || msg->encoding == "8UC1") {
    bytes_per_pixel = 1;
  } else if (msg->encoding == "mono16" || msg->encoding == "16UC1") {
    bytes_per_pixel = 2;
  } else {
    return core::Unsupported(Where(camera_index, frame_index) + ": image encoding '" +
                             msg->encoding + "' is not supported (mono8, mono16)");
  }
  const size_t width = msg->width;
  const size_t height = msg->height;
  const size_t step = msg->step;
  if (width == 0 || height == 0 || width > (1u << 16) || height > (1u << 16) ||
      step < width * bytes_per_pixel || msg->data.size() < step * height) {
    return core::Corrupt(Where(camera_index, frame_index) + ": a " + std::to_string(width) + "x" +
                         std::to_string(height) + " " + msg->encoding + " image with step " +
                         std::to_string(step) + " does not fit its " +
                         std::to_string(msg->data.size()) + " bytes");
  }
  uint64_t unused_fallbacks = 0;  // counted for IMU messages only: Open's counters are final
  BagImage image;
  image.t_ns = StampNs(msg->header.stamp, m.getTime(), &unused_fallbacks);
  image.width = static_cast<int>(width);
  image.height = static_cast<int>(height);
  image.gray.resize(width * height);
  // 16 bit keeps the high byte (value / 256), as io::LoadGrayImage does for 16-bit PNGs.
  const size_t high_byte = msg->is_bigendian ? 0 : 1;
  for (size_t y = 0; y < height; ++y) {
    const uint8_t* src = msg->data.data() + y * step;
    uint8_t* dst = image.gray.data() + y * width;
    if (bytes_per_pixel == 1) {
      std::copy(src, src + width, dst);
    } else {
      for (size_t x = 0; x < width; ++x) dst[x] = src[2 * x + high_byte];
    }
  }
  return image;
}

RosbagReader::RosbagReader(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RosbagReader::~RosbagReader() = default;

const std::string& RosbagReader::path() const { return impl_->path; }
size_t RosbagReader::num_frames(size_t camera_index) const {
  return impl_->frames.at(camera_index).size();
}
const std::vector<BagImuMessage>& RosbagReader::imu() const { return impl_->imu; }
const RosbagCounters& RosbagReader::counters() const { return impl_->counters; }

core::Expected<BagImage> RosbagReader::ReadImage(size_t camera_index, size_t frame_index) {
  LONGMAP_CHECK(camera_index < impl_->frames.size() &&
                    frame_index < impl_->frames[camera_index].size(),
                "RosbagReader::ReadImage out of range");
  try {
    return impl_->Decode(camera_index, frame_index);
  } catch (const std::exception& e) {
    return core::IoError(impl_->Where(camera_index, frame_index) + ": " + e.what());
  }
}

}  // namespace longmap::drivers::replay
