#pragma once

// The iceoryx topics between longmapd's threads, also open to any other process on the robot (a
// recorder, a viewer) through RouDi. Every type is a fixed-capacity POD: iceoryx places it in a
// shared-memory chunk as is, so no pointer, std::vector or std::string may appear here.
//
// Each message carries a per-topic `sequence` (1, 2, 3, ...) assigned by its publisher: a
// subscriber counts the samples its bounded queue dropped as the gaps (sequence_tracker.h).
// Times are host CLOCK_MONOTONIC ns. Quaternions are stored x, y, z, w (Eigen's coeffs()).
//
// Service names: {topics.iceoryx_service, <instance>, <event>} with the instances below.
//
// The big types have an empty user-provided constructor: iceoryx's loan() value-initializes its
// payload, which would zero ~2 MB per frame (../shared/reference/ipc.md, 1.2). Their publishers
// set every field they use.

#include <cstddef>
#include <cstdint>

namespace longmap::daemon {

inline constexpr int kMaxCameras = 2;
inline constexpr int kMaxImageWidth = 1280;
inline constexpr int kMaxImageHeight = 800;
inline constexpr size_t kMaxImageBytes = static_cast<size_t>(kMaxImageWidth) * kMaxImageHeight;
inline constexpr int kMaxImuPerBatch = 64;
inline constexpr int kMaxKeypoints = 600;

// Instance names (the second part of the iceoryx service description).
inline constexpr const char* kFramesInstance = "frames";
inline constexpr const char* kImuInstance = "imu";
inline constexpr const char* kOdometryInstance = "odometry";
inline constexpr const char* kKeyframeInstance = "keyframe_features";
inline constexpr const char* kLocalizationInstance = "localization";

struct CameraImage {
  int32_t width;
  int32_t height;
  int32_t stride;            // bytes per row (>= width)
  uint64_t device_sequence;  // the device's frame counter
  uint8_t pixels[kMaxImageBytes];
};

// One synchronized multi-camera frame (stereo: both images of one instant).
struct FrameMsg {
  FrameMsg() noexcept {}  // NOLINT: deliberately leaves the pixels uninitialized
  uint64_t sequence;
  int64_t t_ns;          // capture time on the IMU clock (rig time offset applied)
  int64_t published_ns;  // when the sensor thread published it: latency starts here
  int32_t num_cameras;
  CameraImage cameras[kMaxCameras];
};

struct ImuSampleMsg {
  int64_t t_ns;
  double accel_mps2[3];
  double gyro_radps[3];
};

struct ImuBatchMsg {
  uint64_t sequence;
  int64_t published_ns;
  int32_t count;
  ImuSampleMsg samples[kMaxImuPerBatch];  // increasing t_ns
};

// VIO status codes as published (vio::VioStatus's values).
enum class OdometryStatus : uint8_t { kInitializing = 0, kTracking = 1, kLost = 2 };

// The VIO state of one frame, in the mission (odometry) frame M.
struct OdometryMsg {
  uint64_t sequence;           // this topic's counter
  uint64_t frame_sequence;     // the FrameMsg it was computed from
  int64_t t_ns;                // the frame's time
  int64_t frame_published_ns;  // FrameMsg::published_ns
  int64_t vio_start_ns;        // VIO took the frame
  int64_t vio_done_ns;         // VIO finished it (and published this)
  uint8_t status;              // OdometryStatus
  uint8_t is_keyframe;
  int32_t num_tracked;  // landmarks with a factor in this frame
  int32_t num_resets;
  double q_M_I[4];  // x y z w
  double p_M_I[3];  // m
  double v_M[3];    // m/s
  double gyro_bias[3];
  double accel_bias[3];
  double frontend_ms;   // feature tracking + stereo matching
  double estimator_ms;  // the engine's estimator (vio::OdometryTiming)
  // vio::VioResult::covariance: 9x9 over [dp (M), dphi (body, R_M_I Exp(dphi)), dv (M)], its
  // upper triangle row-major (odom_covariance.h packs and converts it). Valid if has_covariance.
  uint8_t has_covariance;
  double covariance[45];
};

// A frame chosen for a localization query: its tracked features with their track lengths (the
// longest kMaxKeypoints; loc::FrameLocalizer picks its max_keypoints among them), its odometry
// pose and a copy of its image (camera `camera_index`), so the localization thread needs neither
// a pose history nor the frame, which may be long gone from any queue when VIO lags or the replay
// runs at rate 0. One image copy at the localization rate (a few Hz) costs ~0.1 ms.
struct KeyframeFeaturesMsg {
  KeyframeFeaturesMsg() noexcept {}  // NOLINT: the arrays are filled up to `count`
  uint64_t sequence;
  uint64_t frame_sequence;
  int64_t t_ns;
  int64_t published_ns;
  double q_M_I[4];
  double p_M_I[3];
  int32_t camera_index;
  int32_t count;
  uint64_t track_ids[kMaxKeypoints];
  float u_px[kMaxKeypoints];
  float v_px[kMaxKeypoints];
  int32_t track_lengths[kMaxKeypoints];  // images each track is in, this one included
  CameraImage image;
};

// One localization query's outcome (loc::LocalizationResult, flattened).
struct LocalizationMsg {
  uint64_t sequence;
  uint64_t frame_sequence;
  int64_t t_ns;            // the queried frame's time
  int64_t query_start_ns;  // the localization thread took the features
  int64_t query_done_ns;
  uint8_t status;  // loc::LocalizationStatus
  uint8_t has_T_G_I;
  int32_t num_matches;
  int32_t num_correspondences;
  int32_t num_inliers;
  uint32_t map_generation;  // 1 for the map loaded at start, +1 per successful reload
  double q_G_I[4];
  double p_G_I[3];
  double covariance_I[36];  // of xi in T_G_I * Exp(xi), [rho; phi], row-major
  double q_M_I[4];          // the odometry pose of the same frame (KeyframeFeaturesMsg)
  double p_M_I[3];
  double detect_ms;    // GridDetector (keypoints: detected), else 0
  double describe_ms;  // BRISK on the keypoints, bearings
  double retrieval_ms;
  double covisibility_ms;
  double pose_ms;
  double total_ms;
};

}  // namespace longmap::daemon

namespace longmap::daemon {
// config/roudi.toml's pools are sized for these (chunk header and alignment need < 1 KiB more).
static_assert(sizeof(FrameMsg) + 1024 <= 2 * 1024 * 1024, "FrameMsg outgrew its RouDi pool");
static_assert(sizeof(KeyframeFeaturesMsg) + 1024 <= 2 * 1024 * 1024, "keyframe pool");
static_assert(sizeof(ImuBatchMsg) + 1024 <= 16 * 1024, "IMU pool");
static_assert(sizeof(OdometryMsg) + 256 <= 1024 && sizeof(LocalizationMsg) + 256 <= 1024,
              "small-message pool");
}  // namespace longmap::daemon
