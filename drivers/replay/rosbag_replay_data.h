#pragma once

// ReplayData over a ROS1 bag (rosbag_reader.h: Debian's librosbag-storage, no ROS installation):
// one sensor_msgs/Image topic per camera (mono8 / 8UC1, or mono16 / 16UC1 reduced to its high
// byte like io::LoadGrayImage) and one sensor_msgs/Imu topic. A bag carries no calibration, so
// the rig comes from a calibration file; camera i of the rig is image topic i.
//
// Time is the message's header.stamp (the sensor's time; bag time is when a recorder received
// it), or the bag time when the header stamp is zero (never set). Open() reads the bag's index
// and decodes the IMU messages; images are decoded only in LoadFrame. Errors name the bag and
// the topic. The same data as an ASL folder (AslReplayData) replays identically.

#include <memory>
#include <string>
#include <vector>

#include "drivers/replay/replay_data.h"
#include "drivers/replay/rosbag_reader.h"

namespace longmap::drivers::replay {

struct RosbagTopics {
  std::vector<std::string> image_topics = {"/cam0/image_raw", "/cam1/image_raw"};  // EuRoC's
  std::string imu_topic = "/imu0";

  core::Status Validate() const;  // at least one image topic, no empty or repeated names
};

class RosbagReplayData final : public ReplayData {
 public:
  // `rig` must be valid and have one camera per image topic.
  static core::Expected<std::unique_ptr<RosbagReplayData>> Open(const std::string& bag_path,
                                                                const RosbagTopics& topics,
                                                                sensors::Rig rig);

  std::string Describe() const override { return "ROS1 bag " + reader_->path(); }
  const sensors::Rig& rig() const override { return rig_; }
  const std::vector<sensors::ImuSample>& imu() const override { return imu_; }
  size_t num_cameras() const override { return rig_.cameras.size(); }
  size_t num_frames(size_t camera_index) const override;
  core::Expected<ReplayImage> LoadFrame(size_t camera_index, size_t frame_index) override;

  const RosbagCounters& counters() const { return reader_->counters(); }

 private:
  RosbagReplayData(std::unique_ptr<RosbagReader> reader, sensors::Rig rig);

  std::unique_ptr<RosbagReader> reader_;
  sensors::Rig rig_;
  std::vector<sensors::ImuSample> imu_;
};

}  // namespace longmap::drivers::replay
