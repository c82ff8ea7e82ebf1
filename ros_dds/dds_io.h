#pragma once

// A thin C++ layer over Cyclone DDS's C API (Debian has no C++ binding) for longmap's three
// output topics, shared by longmapd (writers) and `longmap echo` (readers). The idlc-generated C
// types stay inside dds_io.cc; callers see plain structs.
//
// QoS of every writer and reader: RELIABLE (max blocking 100 ms), KEEP_LAST history_depth,
// VOLATILE, data representation XCDR1 (ROS 2's). A RELIABLE writer also serves BEST_EFFORT
// readers (ROS 2's sensor-data profile); late joiners get no history (volatile).
// Which network: CYCLONEDDS_URI (config/cyclonedds.xml restricts it to loopback).

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "shared/core/se3.h"
#include "shared/core/status.h"
#include "shared/core/time.h"

namespace longmap::dds {

enum class TopicType { kPoseStamped, kOdometry, kStatus };
const char* TopicTypeName(TopicType type);  // the DDS type name, "geometry_msgs::msg::dds_::..."

// builtin_interfaces/Time <-> ns (non-negative times only: CLOCK_MONOTONIC).
void SplitStamp(core::TimeNs t_ns, int32_t* sec, uint32_t* nanosec);
core::TimeNs JoinStamp(int32_t sec, uint32_t nanosec);

struct PoseStampedData {
  core::TimeNs stamp_ns = 0;
  std::string frame_id;
  core::SE3 pose;
};

struct OdometryData {
  core::TimeNs stamp_ns = 0;
  std::string frame_id;        // the pose's frame ("odom")
  std::string child_frame_id;  // the body ("base_link"); the twist is in it
  core::SE3 pose;
  core::Matrix6d pose_covariance = core::Matrix6d::Zero();  // ROS order [x y z rx ry rz]
  Eigen::Vector3d linear_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_radps = Eigen::Vector3d::Zero();
  core::Matrix6d twist_covariance = core::Matrix6d::Zero();
};

struct StatusData {
  core::TimeNs stamp_ns = 0;
  std::string frame_id;
  uint8_t localization_state = 0;
  std::string localization_state_name;
  uint8_t vio_status = 0;
  int32_t last_num_inliers = 0;
  double t_g_m_age_s = -1.0;
  core::SE3 T_G_M;
  uint32_t map_generation = 0;
  uint64_t frames_in = 0;
  uint64_t frames_processed = 0;
  uint64_t frames_dropped = 0;
  uint64_t poses_published = 0;
  uint64_t localization_queries = 0;
  uint64_t localization_accepted = 0;
  uint64_t localization_rejected = 0;
  double latency_p50_ms = 0.0;
  double latency_p99_ms = 0.0;
  double latency_max_ms = 0.0;
  double vio_p50_ms = 0.0;
  double localization_p50_ms = 0.0;
};

class Participant {
 public:
  static core::Expected<std::unique_ptr<Participant>> Create(int domain);
  ~Participant();  // deletes every writer, reader and topic created from it
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;
  int32_t handle() const { return handle_; }

 private:
  explicit Participant(int32_t handle) : handle_(handle) {}
  int32_t handle_;
};

class Writer {
 public:
  static core::Expected<std::unique_ptr<Writer>> Create(Participant* participant, TopicType type,
                                                        const std::string& topic,
                                                        int history_depth);
  ~Writer();
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  // The overload must match the writer's type (LONGMAP_CHECK).
  core::Status Write(const PoseStampedData& data);
  core::Status Write(const OdometryData& data);
  core::Status Write(const StatusData& data);
  int MatchedReaders() const;
  TopicType type() const { return type_; }

 private:
  Writer(int32_t topic, int32_t writer, TopicType type)
      : topic_(topic), writer_(writer), type_(type) {}
  int32_t topic_;
  int32_t writer_;
  TopicType type_;
};

struct ReceivedSample {
  TopicType type = TopicType::kPoseStamped;
  PoseStampedData pose;          // kPoseStamped; also the pose part of kOdometry
  OdometryData odometry;         // kOdometry
  StatusData status;             // kStatus
  core::TimeNs received_ns = 0;  // CLOCK_MONOTONIC when taken
};

class Reader {
 public:
  static core::Expected<std::unique_ptr<Reader>> Create(Participant* participant, TopicType type,
                                                        const std::string& topic,
                                                        int history_depth);
  ~Reader();
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  // Waits up to timeout_ns for data and takes one sample; nullopt on timeout.
  core::Expected<std::optional<ReceivedSample>> Take(core::TimeNs timeout_ns);
  int MatchedWriters() const;

 private:
  Reader(int32_t topic, int32_t reader, int32_t waitset, TopicType type)
      : topic_(topic), reader_(reader), waitset_(waitset), type_(type) {}
  int32_t topic_;
  int32_t reader_;
  int32_t waitset_;
  TopicType type_;
};

}  // namespace longmap::dds
