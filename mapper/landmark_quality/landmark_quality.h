#pragma once

// Landmark quality with maplab's rules and defaults (vi-map/landmark-quality-metrics.cc). A
// landmark is bad when
//   - it has fewer than min_observers observations (maplab counts backlinks, so two cameras of one
//     vertex count twice), or
//   - the largest angle between any two of its incidence rays (observer centre - landmark, unit,
//     in G) is below min_observation_angle_deg: too little parallax to fix its depth, or
//   - its closest observer, by signed distance, is nearer than min_distance_m or farther than
//     max_distance_m. The distance to a camera is signed: negative when the landmark is behind
//     that camera (z_C < 0), so any observer that has it behind fails the minimum;
// and good otherwise. Observers and landmark may belong to different missions: rays are formed in G.

#include <cstdint>

#include "shared/core/progress.h"
#include "shared/core/status.h"
#include "shared/map/map.h"

namespace longmap::landmark_quality {

struct LandmarkQualityOptions {
  int min_observers = 4;                   // observations
  double min_observation_angle_deg = 5.0;  // deg, max pairwise incidence-ray angle must reach it
  double min_distance_m = 0.05;            // m, signed distance to the closest observer
  double max_distance_m = 40.0;            // m

  core::Status Validate() const;
};

map::LandmarkQuality EvaluateLandmarkQuality(const map::Map& map, const map::Landmark& landmark,
                                             const LandmarkQualityOptions& options);

struct LandmarkQualityResult {
  int64_t good = 0;
  int64_t bad = 0;
  int64_t removed = 0;
};

// Sets the quality of every landmark; with `remove_bad`, deletes the bad ones (and their
// observations) instead. `progress` (optional) counts landmarks evaluated.
core::Expected<LandmarkQualityResult> UpdateLandmarkQuality(
    map::Map* map, const LandmarkQualityOptions& options, bool remove_bad = false,
    core::ProgressReporter* progress = nullptr);

}  // namespace longmap::landmark_quality
