#pragma once

// A recorded session as ReplaySource reads it: the rig, every IMU sample (small: kept in
// memory), and per camera a count of frames loaded one at a time on request (images are
// gigabytes). Implementations: AslReplayData (asl_replay_data.h), RosbagReplayData
// (rosbag_replay_data.h).
//
// Threading: ReplaySource calls LoadFrame from its one prefetch thread only, and per camera in
// increasing index order (starting over at 0 for each loop of a looped replay), so an
// implementation need not be thread-safe.

#include <cstddef>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "shared/core/status.h"
#include "shared/core/time.h"
#include "shared/sensors/imu.h"
#include "shared/sensors/rig.h"

namespace longmap::drivers::replay {

struct ReplayImage {
  core::TimeNs t_ns = 0;  // recording time
  cv::Mat gray;           // CV_8UC1
};

class ReplayData {
 public:
  virtual ~ReplayData() = default;
  // "ASL folder /data/MH_01" / "ROS1 bag /data/MH_01.bag", for messages.
  virtual std::string Describe() const = 0;
  virtual const sensors::Rig& rig() const = 0;
  // Strictly increasing in time.
  virtual const std::vector<sensors::ImuSample>& imu() const = 0;
  virtual size_t num_cameras() const = 0;
  virtual size_t num_frames(size_t camera_index) const = 0;
  // The frame as 8-bit grey, or an error naming the source, camera and frame.
  virtual core::Expected<ReplayImage> LoadFrame(size_t camera_index, size_t frame_index) = 0;
};

}  // namespace longmap::drivers::replay
