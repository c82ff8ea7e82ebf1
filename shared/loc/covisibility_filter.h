#pragma once

// Covisibility filtering of descriptor matches (maplab's matching-based engine, maplab.md 3.3):
// true matches of one query frame land on a few map keyframes that see the same place, and those
// keyframes are linked through the landmarks they share; wrong matches scatter over the whole map.
//   1. group the matches by database keyframe and score each keyframe by its match count
//      ("accumulation");
//   2. keep the best `keyframe_fraction` of the keyframes that have matches (at least
//      `min_keyframes`);
//   3. link matches that share a keyframe or a landmark (union-find over keyframe and landmark
//      nodes) and keep the largest connected component, if it has more than
//      `min_component_matches` matches;
//   4. make the survivors unique per (query keypoint, landmark), keeping the smallest distance.
// What survives are the 2D-3D correspondences handed to RANSAC.

#include <cstdint>
#include <span>
#include <vector>

#include "shared/core/status.h"
#include "shared/loc/inverted_multi_index.h"

namespace longmap::loc {

struct CovisibilityOptions {
  double keyframe_fraction = 0.25;   // best-scoring fraction of matched keyframes kept (maplab)
  int min_keyframes = 4;             // ... but at least this many (maplab)
  int min_component_matches = 10;    // the component needs more matches than this (maplab)
  core::Status Validate() const;
};

// A 2D-3D correspondence candidate: query keypoint <-> map landmark.
struct Correspondence {
  uint32_t query = 0;
  uint32_t landmark = 0;
  float distance = 0.0f;
  bool operator==(const Correspondence&) const = default;
};

struct CovisibilityResult {
  bool accepted = false;              // the largest component passed min_component_matches
  int num_matches = 0;                // input matches
  int num_keyframes = 0;              // keyframes with at least one match
  int num_kept_keyframes = 0;         // after the score fraction
  int num_components = 0;             // among the kept matches
  int largest_component_matches = 0;
  std::vector<Correspondence> correspondences;  // sorted by (query, landmark); empty if rejected
};

CovisibilityResult FilterByCovisibility(std::span<const IndexMatch> matches,
                                        const CovisibilityOptions& options);

}  // namespace longmap::loc
