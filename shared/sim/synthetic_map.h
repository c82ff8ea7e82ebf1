#pragma once

// A synthetic localization database at any scale (the paper's: 21k keyframes, 435k landmarks,
// 7.3M descriptors) with realistic structure, and query frames against it, for
// `longmap bench-loc --synthetic`, the benchmark and the tests.
//   - Keyframes every `keyframe_spacing_m` along a smooth, winding ground path, camera looking
//     ahead (z forward, y down).
//   - Each landmark is seen by 3 + Poisson(13.8) consecutive keyframes (the paper's 7.3M / 435k
//     = 16.8 observations), so neighbouring keyframes share landmarks as in a real map; it lies
//     4..30 m ahead of its last observer, inside that camera's field of view.
//   - Descriptors come from the appearance model (synthetic_descriptors.h): one track per
//     landmark, with drift along the track.
// A query is a perturbed keyframe pose that sees up to N map landmarks (fresh observations, pixel
// noise) plus distractor keypoints of unmapped structure, shuffled.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "shared/core/se3.h"
#include "shared/loc/localization_database.h"
#include "shared/sim/synthetic_descriptors.h"

namespace longmap::sim {

struct SyntheticMapOptions {
  int num_keyframes = 21000;
  int num_landmarks = 435000;
  int min_observations = 3;             // per landmark
  double extra_observations_mean = 13.8;  // + Poisson(mean) observations per landmark
  double keyframe_spacing_m = 0.5;
  double min_depth_m = 4.0;             // landmark depth in its last observer
  double max_depth_m = 30.0;
  double focal_length_px = 460.0;       // pinhole camera of the keyframes and queries
  int width_px = 752;
  int height_px = 480;
  AppearanceModelOptions appearance;
  uint64_t seed = 11;
};

struct SyntheticMap {
  SyntheticMapOptions options;
  loc::LocalizationDatabase database;
  std::vector<core::SE3> T_G_C_keyframes;
  std::vector<float> landmark_appearance;      // num_landmarks x num_coefficients
  std::vector<uint32_t> keyframe_offsets;      // CSR: landmarks seen by each keyframe
  std::vector<uint32_t> keyframe_landmarks;
};

SyntheticMap GenerateSyntheticMap(const SyntheticMapOptions& options, const AppearanceModel& model);

struct SyntheticQueryOptions {
  int num_map_keypoints = 350;     // at most, of the landmarks the keyframe sees
  int num_distractors = 350;       // keypoints of unmapped structure
  double position_noise_m = 0.3;   // query pose offset from the keyframe, per axis (std)
  double rotation_noise_rad = 0.03;
  double pixel_noise = 0.5;        // keypoint noise, px (std)
  double appearance_noise_scale = 1.0;  // > 1: appearance change since mapping
};

struct SyntheticQuery {
  core::SE3 T_G_C;                          // ground truth
  uint32_t keyframe = 0;                    // the keyframe it was generated near
  std::vector<loc::Descriptor> descriptors;
  std::vector<Eigen::Vector3d> bearings_C;  // unit
  std::vector<int64_t> true_landmark;       // -1 for distractors
};

SyntheticQuery GenerateSyntheticQuery(const SyntheticMap& map, const AppearanceModel& model,
                                      uint32_t keyframe, const SyntheticQueryOptions& options,
                                      FastNormalSampler* rng);

}  // namespace longmap::sim
