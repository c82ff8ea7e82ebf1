#include "drivers/replay/rosbag_replay_data.h"

#include <cstring>
#include <set>
#include <utility>

namespace longmap::drivers::replay {

core::Status RosbagTopics::Validate() const {
  if (image_topics.empty()) return core::InvalidArgument("no image topic given");
  std::set<std::string> seen;
  for (const std::string& topic : image_topics) {
    if (topic.empty()) return core::InvalidArgument("an image topic name is empty");
    if (!seen.insert(topic).second) {
      return core::InvalidArgument("image topic '" + topic + "' is given twice");
    }
  }
  if (imu_topic.empty()) return core::InvalidArgument("the IMU topic name is empty");
  if (seen.count(imu_topic) != 0) {
    return core::InvalidArgument("topic '" + imu_topic + "' is both an image and the IMU topic");
  }
  return {};
}

core::Expected<std::unique_ptr<RosbagReplayData>> RosbagReplayData::Open(
    const std::string& bag_path, const RosbagTopics& topics, sensors::Rig rig) {
  LONGMAP_RETURN_IF_ERROR(topics.Validate().WithContext(bag_path));
  LONGMAP_RETURN_IF_ERROR(rig.Validate().WithContext(bag_path + ": calibration"));
  if (rig.cameras.size() != topics.image_topics.size()) {
    return core::InvalidArgument(bag_path + ": the calibration has " +
                                 std::to_string(rig.cameras.size()) + " cameras but " +
                                 std::to_string(topics.image_topics.size()) +
                                 " image topics are given (camera i is image topic i)");
  }
  LONGMAP_ASSIGN_OR_RETURN(std::unique_ptr<RosbagReader> reader,
                           RosbagReader::Open(bag_path, topics.image_topics, topics.imu_topic));
  return std::unique_ptr<RosbagReplayData>(new RosbagReplayData(std::move(reader), std::move(rig)));
}

RosbagReplayData::RosbagReplayData(std::unique_ptr<RosbagReader> reader, sensors::Rig rig)
    : reader_(std::move(reader)), rig_(std::move(rig)) {
  imu_.reserve(reader_->imu().size());
  for (const BagImuMessage& m : reader_->imu()) {
    sensors::ImuSample sample;
    sample.t_ns = m.t_ns;
    sample.accel_mps2 = {m.accel_mps2[0], m.accel_mps2[1], m.accel_mps2[2]};
    sample.gyro_radps = {m.gyro_radps[0], m.gyro_radps[1], m.gyro_radps[2]};
    imu_.push_back(sample);
  }
}

size_t RosbagReplayData::num_frames(size_t camera_index) const {
  return reader_->num_frames(camera_index);
}

core::Expected<ReplayImage> RosbagReplayData::LoadFrame(size_t camera_index, size_t frame_index) {
  LONGMAP_ASSIGN_OR_RETURN(BagImage image, reader_->ReadImage(camera_index, frame_index));
  ReplayImage out;
  out.t_ns = image.t_ns;
  out.gray.create(image.height, image.width, CV_8UC1);
  std::memcpy(out.gray.data, image.gray.data(), image.gray.size());
  return out;
}

}  // namespace longmap::drivers::replay
