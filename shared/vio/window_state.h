#pragma once

// The estimator state, in one place (OpenVINS' State): the frames of the sliding window with
// their parameter blocks and observations, the landmarks anchored in them, and the prior left by
// marginalization. Parameter blocks live inside heap-allocated frames and unordered_map nodes,
// so their addresses (which Ceres and the prior hold) stay valid while the window changes.
//
// Invariants: frames are in time order; every frame but possibly the newest is a keyframe; a
// landmark's anchor is a keyframe of the window; a landmark uses only observations of frames
// at or after its anchor (observations of older frames went into the prior already, belong
// to an earlier landmark of the same track that left with its anchor, or were dropped when the
// landmark was handed over to a newer anchor: window_landmarks.h).

#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

#include "shared/core/time.h"
#include "shared/sensors/imu.h"
#include "shared/vio/imu_factor.h"
#include "shared/vio/imu_preintegration.h"
#include "shared/vio/marginalization.h"
#include "shared/vio/pose_manifold.h"

namespace longmap::vio {

struct Observation {
  Eigen::Vector2d uv_px = Eigen::Vector2d::Zero();
  double sigma_px = 1.0;
};

// observations[c]: track id -> observation in camera c.
using ObservationSet = std::vector<std::unordered_map<uint64_t, Observation>>;

// A frame as the estimator took it in, before it joins the window (tracking) or the
// initializer's buffer.
struct PendingFrame {
  int64_t id = 0;  // sequence number of the frame in the session
  core::TimeNs t_ns = 0;
  ObservationSet observations;
};

struct WindowFrame {
  int64_t id = 0;  // sequence number of the frame in the session
  core::TimeNs t_ns = 0;
  bool is_keyframe = false;
  PoseBlock pose = PoseBlock::Zero();                  // T_M_I
  SpeedBiasBlock speed_bias = SpeedBiasBlock::Zero();  // v_M, bg, ba
  ObservationSet observations;
  // From the previous frame of the window to this one (none for the oldest), and the raw samples
  // it was integrated from, to re-integrate when the bias estimate moves away.
  std::optional<ImuPreintegration> imu;
  std::vector<sensors::ImuSample> imu_samples;

  NavState State() const { return FromBlocks(pose.data(), speed_bias.data()); }
  void SetState(const NavState& s) {
    pose = ToPoseBlock(s.T_M_I);
    speed_bias = ToSpeedBiasBlock(s);
  }
  StateBlock PoseStateBlock() { return {pose.data(), true, kPoseAmbientSize}; }
  StateBlock SpeedBiasStateBlock() { return {speed_bias.data(), false, kSpeedBiasSize}; }
};

struct Landmark {
  uint64_t track_id = 0;
  int64_t anchor_frame_id = 0;
  int anchor_camera = 0;
  Eigen::Vector3d bearing_Ca = Eigen::Vector3d::UnitZ();  // unit, anchor camera
  double inverse_distance = 0.0;                          // rho (1/m), valid if initialized
  bool initialized = false;

  StateBlock InverseDistanceBlock() { return {&inverse_distance, false, 1}; }
};

struct WindowState {
  std::deque<std::unique_ptr<WindowFrame>> frames;   // oldest first
  std::unordered_map<uint64_t, Landmark> landmarks;  // by track id
  std::unique_ptr<LinearPrior> prior;
  Eigen::Vector3d g_M = Eigen::Vector3d(0.0, 0.0, -9.81);

  WindowFrame* FindFrame(int64_t id) {
    for (auto& f : frames) {
      if (f->id == id) return f.get();
    }
    return nullptr;
  }
  int NumKeyframes() const {
    int n = 0;
    for (const auto& f : frames) n += f->is_keyframe ? 1 : 0;
    return n;
  }
  void Clear() {
    frames.clear();
    landmarks.clear();
    prior.reset();
  }
};

}  // namespace longmap::vio
