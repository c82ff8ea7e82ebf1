#pragma once

// Landmark merging (maplab's `lc`): landmarks that the loop detector matched (the same 3D point
// seen as two landmarks, in two missions or on two visits of one mission) become one.
//
//  1. Each match is checked: both landmarks still exist, both are in anchored missions (else
//     their positions in G mean nothing), and their positions in G are within max_distance_m
//     (a wrong descriptor match that survived RANSAC as an inlier is rare but not impossible).
//  2. Accepted matches are joined by union-find into groups: a point seen on three visits is
//     matched pairwise and merges into one landmark.
//  3. In each group the landmark with the most observations is kept (ties: the smaller id); every
//     observation of the others moves to it through Map::RemoveObservation / AddObservation, so
//     both halves of the observation relation follow and no observation is lost.
//  4. The kept landmark's position becomes the observation-weighted mean of the group's
//     positions, each re-expressed in the kept landmark's mission frame,
//       p_Mk = T_G_Mk^-1 * T_G_Mo * p_Mo,
//     and its quality is re-evaluated (mapper/landmark_quality/landmark_quality.h) with the new
//     observers.

#include <cstdint>
#include <span>

#include "mapper/landmark_quality/landmark_quality.h"
#include "mapper/loop_closure/loop_detection.h"
#include "shared/core/progress.h"
#include "shared/core/status.h"
#include "shared/map/map.h"

namespace longmap::landmark_merging {

struct LandmarkMergingOptions {
  double max_distance_m = 1.0;  // m, largest distance in G between two landmarks merged
  landmark_quality::LandmarkQualityOptions quality;  // re-applied to every kept landmark

  core::Status Validate() const;
};

struct LandmarkMergingReport {
  int64_t matches = 0;             // input matches
  int64_t rejected_missing = 0;    // a landmark no longer exists (or matched itself)
  int64_t rejected_unanchored = 0; // a landmark in a mission without a known base frame
  int64_t rejected_distance = 0;   // farther apart than max_distance_m
  int64_t groups = 0;              // landmarks that absorbed others
  int64_t landmarks_merged = 0;    // landmarks absorbed (and removed)
  int64_t observations_moved = 0;
  int64_t across_missions = 0;     // absorbed landmarks of another mission than the kept one
};

// Merges in place. Fails (map unchanged) on invalid options. `progress` (optional) counts the
// groups of matched landmarks, merged or left alone.
core::Expected<LandmarkMergingReport> MergeLandmarks(
    map::Map* map, std::span<const loop_closure::LandmarkMatch> matches,
    const LandmarkMergingOptions& options, core::ProgressReporter* progress = nullptr);

}  // namespace longmap::landmark_merging
