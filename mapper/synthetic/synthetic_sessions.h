#pragma once

// Several sessions of one synthetic world, as separately recorded single-session maps would be
// before `longmap build`: for the tests of alignment, loop closure, landmark merging and the
// build pipeline. Its own library target (longmap::mapper_synthetic), not part of longmap_mapper.
//
// World W: a ring-shaped corridor. The robot drives counter-clockwise on a circle of radius
// route_radius_m; its camera (EuRoC cam0 intrinsics) looks outward at a wall of points on a
// cylinder of radius wall_radius_m (+-0.5 m), heights in [-1.5, 1.5] m. Each world point has one
// random 512-bit descriptor; every observation of it flips descriptor_bit_flips random bits.
//
// A session covers the arc [start_turns, start_turns + length_turns] of the ring (in turns; more
// than 1 revisits the start). Its odometry frame M is placed in W by T_W_M (a yaw and an offset,
// as VIO's gravity-aligned frames are), and its vertices' estimates drift: each step's measured
// relative pose is the true one times Exp(noise) (with a constant yaw bias), chained from the
// true first pose. Every session stores
//  - vertices at the drifting estimate, with ground truth T_W_I_ground_truth = the true pose;
//  - keypoints at the true projections (plus pixel noise) with their descriptors, and clutter;
//  - one landmark per track: a world point's consecutive observations in one session form a
//    track, and a gap of more than max_track_gap vertices starts a new landmark (a revisit is a
//    new landmark, as a real front end makes it). A landmark's p_M is the world point mapped
//    through its first observer's estimated pose (locally consistent, globally drifting), quality
//    good when it has min_observers observations and bad otherwise;
//  - relative-pose edges with the step's measurement and the noise covariance (no IMU edges).
// Missions come in session order, none with a known base frame, T_G_M = identity.

#include <cstdint>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

#include "shared/core/se3.h"
#include "shared/core/status.h"
#include "shared/map/map.h"

namespace longmap::synthetic {

struct SyntheticSessionSpec {
  double start_turns = 0.0;   // where on the ring it starts (0..1 = one turn)
  double length_turns = 0.5;  // how far it drives, turns
  double yaw_rad = 0.0;       // of T_W_M
  Eigen::Vector3d offset_m = Eigen::Vector3d::Zero();  // translation of T_W_M, m
};

struct SyntheticSessionsOptions {
  std::vector<SyntheticSessionSpec> sessions = {{}, {0.1, 0.5, 0.7, {3.0, -2.0, 0.0}}};
  double route_radius_m = 6.0;
  double wall_radius_m = 10.0;
  double landmarks_per_m2 = 4.0;    // world points per m^2 of wall
  double vertex_spacing_m = 0.3;    // along the route
  double vertex_period_s = 0.1;     // between vertices
  double max_range_m = 8.0;         // farthest point a camera observes
  double pixel_noise_px = 0.5;
  int descriptor_bit_flips = 8;     // per observation, of 512
  double clutter_fraction = 0.2;    // keypoints observing nothing, per observed one
  int max_track_gap = 3;            // vertices a track may skip before it becomes a new landmark
  int min_observers = 4;            // good quality threshold of the stored landmarks
  // Odometry noise per step (standard deviations) and a yaw bias per step.
  double step_translation_sigma_m = 0.0;
  double step_rotation_sigma_rad = 0.0;
  double step_yaw_bias_rad = 0.0;
  uint64_t seed = 1;

  core::Status Validate() const;
};

struct SyntheticSessions {
  map::Map map;  // every session a mission, unaligned
  std::vector<map::MissionId> missions;  // in session order
  // The truth: T_W_M of each mission (so the true T_G_M of mission k given mission 0 as G is
  // T_W_M0^-1 T_W_Mk when mission 0 has no drift) and each landmark's world point.
  std::unordered_map<map::MissionId, core::SE3> true_T_W_M;
  std::unordered_map<map::LandmarkId, Eigen::Vector3d> p_W;
  std::unordered_map<map::LandmarkId, int> world_point;  // landmark -> world point index
};

core::Expected<SyntheticSessions> BuildSyntheticSessions(const SyntheticSessionsOptions& options,
                                                         map::IdGenerator* ids);

}  // namespace longmap::synthetic
