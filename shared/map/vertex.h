#pragma once

// A vertex is one state of the robot in a mission: its pose, velocity and IMU biases, and what each
// camera of the rig saw at that time. The keypoint -> landmark links here are the forward half of
// the observation relation; Landmark::observations is the backward half. Both are kept in step by
// Map::AddObservation / Map::RemoveObservation, so change VisualFrame::landmark_ids only through
// those (CheckConsistency catches anything else).

#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "shared/core/se3.h"
#include "shared/core/time.h"
#include "shared/map/id.h"

namespace longmap::map {

// OpenCV BRISK descriptors are 512 bits.
constexpr int kDescriptorBytes = 64;
// VisualFrame::track_ids entry of a keypoint that belongs to no feature track.
constexpr int64_t kNoTrack = -1;

struct Keypoint {
  Eigen::Vector2d uv_px = Eigen::Vector2d::Zero();  // pixel, centre of the top-left pixel = (0, 0)
  double scale_px = 0.0;                            // detector scale (keypoint size), px
  double orientation_rad = 0.0;                     // detector orientation, rad
  double uncertainty_px = 1.0;                      // standard deviation of uv_px, px
};

// Everything one camera saw at one vertex. All vectors have one entry per keypoint, except
// descriptors, which holds kDescriptorBytes per keypoint contiguously (row k = keypoint k) so that
// a frame's descriptors are one block for matching and for storage.
struct VisualFrame {
  std::vector<Keypoint> keypoints;
  std::vector<uint8_t> descriptors;
  std::vector<int64_t> track_ids;
  std::vector<LandmarkId> landmark_ids;  // invalid id: the keypoint observes no landmark

  size_t size() const { return keypoints.size(); }
  const uint8_t* descriptor(size_t k) const { return descriptors.data() + k * kDescriptorBytes; }
  // Appends a keypoint that observes nothing yet; `descriptor` points to kDescriptorBytes bytes.
  void AddKeypoint(const Keypoint& keypoint, const uint8_t* descriptor, int64_t track_id = kNoTrack) {
    keypoints.push_back(keypoint);
    descriptors.insert(descriptors.end(), descriptor, descriptor + kDescriptorBytes);
    track_ids.push_back(track_id);
    landmark_ids.emplace_back();
  }
};

struct Vertex {
  VertexId id;
  MissionId mission_id;
  core::TimeNs t_ns = 0;
  core::SE3 T_M_I;                                      // IMU/body in the mission frame
  Eigen::Vector3d v_M = Eigen::Vector3d::Zero();        // velocity of I in M, m/s
  Eigen::Vector3d accel_bias = Eigen::Vector3d::Zero();  // m/s^2, IMU frame
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();   // rad/s, IMU frame
  std::vector<VisualFrame> frames;                      // one per camera of the mission's rig

  // The dataset's ground truth T_W_I (W: the ground-truth system's frame, unrelated to M or G).
  // EVALUATION ONLY: no estimation or mapping algorithm may read it. It rides along so that eval
  // tools can align and score trajectories after keyframing has removed vertices.
  std::optional<core::SE3> T_W_I_ground_truth;
};

}  // namespace longmap::map
