#include "shared/sim/synthetic_map.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "shared/core/check.h"
#include "shared/core/so3.h"

namespace longmap::sim {
namespace {

// Camera looking along heading theta in the ground plane: z forward, x right, y down.
core::SE3 GroundCamera(const Eigen::Vector3d& position, double theta) {
  Eigen::Matrix3d R_G_C;
  R_G_C.col(2) = Eigen::Vector3d(std::cos(theta), std::sin(theta), 0.0);
  R_G_C.col(0) = Eigen::Vector3d(std::sin(theta), -std::cos(theta), 0.0);
  R_G_C.col(1) = R_G_C.col(2).cross(R_G_C.col(0));
  return core::SE3(R_G_C, position);
}

}  // namespace

SyntheticMap GenerateSyntheticMap(const SyntheticMapOptions& options, const AppearanceModel& model) {
  LONGMAP_CHECK(options.num_keyframes > options.min_observations, "too few keyframes");
  LONGMAP_CHECK(options.num_landmarks >= 1, "no landmarks");
  SyntheticMap map;
  map.options = options;
  FastNormalSampler rng(options.seed);
  std::mt19937_64 poisson_rng(options.seed ^ 0x5DEECE66Dull);
  std::poisson_distribution<int> extra(options.extra_observations_mean);

  // Winding path: the heading integrates two slow sinusoids.
  map.T_G_C_keyframes.reserve(options.num_keyframes);
  Eigen::Vector3d position(0.0, 0.0, 1.5);
  for (int i = 0; i < options.num_keyframes; ++i) {
    const double s = i * options.keyframe_spacing_m;
    const double theta = 0.8 * std::sin(s / 60.0) + 1.5 * std::sin(s / 400.0);
    map.T_G_C_keyframes.push_back(GroundCamera(position, theta));
    position += options.keyframe_spacing_m * Eigen::Vector3d(std::cos(theta), std::sin(theta), 0.0);
  }

  const int k = model.num_coefficients();
  map.landmark_appearance.resize(static_cast<size_t>(options.num_landmarks) * k);
  loc::LocalizationDatabase& db = map.database;
  db.num_keyframes = static_cast<uint32_t>(options.num_keyframes);
  db.p_G_landmarks.resize(options.num_landmarks);
  const size_t expected = static_cast<size_t>(
      options.num_landmarks * (options.min_observations + options.extra_observations_mean) * 1.01);
  db.descriptors.reserve(expected);
  db.landmark_of.reserve(expected);
  db.keyframe_of.reserve(expected);
  std::vector<loc::Descriptor> track;
  const double half_w = 0.45 * options.width_px / options.focal_length_px;
  const double half_h = 0.45 * options.height_px / options.focal_length_px;
  for (int l = 0; l < options.num_landmarks; ++l) {
    const int n_obs = std::min(options.num_keyframes, options.min_observations + extra(poisson_rng));
    const int first = static_cast<int>(rng.NextUniform() * (options.num_keyframes - n_obs + 1));
    const int last = first + n_obs - 1;
    const double depth = options.min_depth_m + (options.max_depth_m - options.min_depth_m) * rng.NextUniform();
    const Eigen::Vector3d p_C((2.0 * rng.NextUniform() - 1.0) * half_w * depth,
                              (2.0 * rng.NextUniform() - 1.0) * half_h * depth, depth);
    db.p_G_landmarks[l] = map.T_G_C_keyframes[last] * p_C;

    float* c = map.landmark_appearance.data() + static_cast<size_t>(l) * k;
    model.SampleLandmark(&rng, c);
    track.resize(n_obs);
    model.ObserveTrack(c, n_obs, 1.0, &rng, track.data());
    for (int o = 0; o < n_obs; ++o) {
      db.descriptors.push_back(track[o]);
      db.landmark_of.push_back(static_cast<uint32_t>(l));
      db.keyframe_of.push_back(static_cast<uint32_t>(first + o));
    }
  }

  map.keyframe_offsets.assign(options.num_keyframes + 1, 0);
  for (uint32_t kf : db.keyframe_of) ++map.keyframe_offsets[kf + 1];
  for (int i = 0; i < options.num_keyframes; ++i) map.keyframe_offsets[i + 1] += map.keyframe_offsets[i];
  map.keyframe_landmarks.resize(db.keyframe_of.size());
  std::vector<uint32_t> cursor(map.keyframe_offsets.begin(), map.keyframe_offsets.end() - 1);
  for (size_t i = 0; i < db.keyframe_of.size(); ++i) {
    map.keyframe_landmarks[cursor[db.keyframe_of[i]]++] = db.landmark_of[i];
  }
  return map;
}

SyntheticQuery GenerateSyntheticQuery(const SyntheticMap& map, const AppearanceModel& model,
                                      uint32_t keyframe, const SyntheticQueryOptions& options,
                                      FastNormalSampler* rng) {
  LONGMAP_CHECK(keyframe < map.T_G_C_keyframes.size(), "query keyframe out of range");
  const SyntheticMapOptions& mo = map.options;
  SyntheticQuery query;
  query.keyframe = keyframe;
  core::Vector6d xi;
  for (int i = 0; i < 3; ++i) xi[i] = options.position_noise_m * rng->Next();
  for (int i = 3; i < 6; ++i) xi[i] = options.rotation_noise_rad * rng->Next();
  query.T_G_C = map.T_G_C_keyframes[keyframe] * core::SE3::Exp(xi);
  const core::SE3 T_C_G = query.T_G_C.Inverse();
  const double cx = 0.5 * (mo.width_px - 1);
  const double cy = 0.5 * (mo.height_px - 1);
  const double f = mo.focal_length_px;

  std::vector<uint32_t> visible;
  for (uint32_t i = map.keyframe_offsets[keyframe]; i < map.keyframe_offsets[keyframe + 1]; ++i) {
    const uint32_t l = map.keyframe_landmarks[i];
    const Eigen::Vector3d p_C = T_C_G * map.database.p_G_landmarks[l];
    if (p_C.z() < 0.5) continue;
    const double u = f * p_C.x() / p_C.z() + cx;
    const double v = f * p_C.y() / p_C.z() + cy;
    if (u >= 0 && u < mo.width_px && v >= 0 && v < mo.height_px) visible.push_back(l);
  }
  // Partial Fisher-Yates: a uniform subset of the visible landmarks.
  const size_t n_map = std::min<size_t>(visible.size(), static_cast<size_t>(options.num_map_keypoints));
  for (size_t i = 0; i < n_map; ++i) {
    const size_t j = i + static_cast<size_t>(rng->NextUniform() * (visible.size() - i));
    std::swap(visible[i], visible[j]);
  }
  const int k = model.num_coefficients();
  std::vector<float> fresh(static_cast<size_t>(k));
  auto add = [&](const float* coefficients, const Eigen::Vector2d& uv, int64_t landmark) {
    loc::Descriptor d;
    model.ObserveTrack(coefficients, 1, options.appearance_noise_scale, rng, &d);
    query.descriptors.push_back(d);
    query.bearings_C.push_back(Eigen::Vector3d((uv.x() - cx) / f, (uv.y() - cy) / f, 1.0).normalized());
    query.true_landmark.push_back(landmark);
  };
  for (size_t i = 0; i < n_map; ++i) {
    const uint32_t l = visible[i];
    const Eigen::Vector3d p_C = T_C_G * map.database.p_G_landmarks[l];
    const Eigen::Vector2d uv(f * p_C.x() / p_C.z() + cx + options.pixel_noise * rng->Next(),
                             f * p_C.y() / p_C.z() + cy + options.pixel_noise * rng->Next());
    add(map.landmark_appearance.data() + static_cast<size_t>(l) * k, uv, l);
  }
  for (int i = 0; i < options.num_distractors; ++i) {
    model.SampleLandmark(rng, fresh.data());
    add(fresh.data(), Eigen::Vector2d(rng->NextUniform() * mo.width_px, rng->NextUniform() * mo.height_px), -1);
  }
  // Shuffle so that nothing downstream can exploit the order.
  for (size_t i = query.descriptors.size(); i > 1; --i) {
    const size_t j = static_cast<size_t>(rng->NextUniform() * i);
    std::swap(query.descriptors[i - 1], query.descriptors[j]);
    std::swap(query.bearings_C[i - 1], query.bearings_C[j]);
    std::swap(query.true_landmark[i - 1], query.true_landmark[j]);
  }
  return query;
}

}  // namespace longmap::sim
