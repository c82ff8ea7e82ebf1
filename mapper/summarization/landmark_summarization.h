#pragma once

// Landmark summarization of a map for localization (maplab's `lsparsify`): keep the `keep`
// landmarks most useful for localization such that every keyframe (vertex) still sees at least
// min_per_keyframe of them where it saw that many before, solved as the ILP of
// coverage_selection.h with
//   s_l = the landmark's observation count (how often it was re-observed: maplab's score),
//   r_k = min(min_per_keyframe, number of candidate landmarks keyframe k sees),
//   lambda = slack_weight, or max_l s_l + 1 when 0 (coverage before score).
// Candidates are the landmarks that are not bad and have observations; bad landmarks are always
// removed (no localization map wants them). Removed landmarks leave through Map::RemoveLandmark,
// which unlinks their observations, so the map stays consistent.

#include <cstdint>

#include "mapper/summarization/coverage_selection.h"
#include "shared/core/progress.h"
#include "shared/core/status.h"
#include "shared/map/map.h"

namespace longmap::mapper {

struct SummarizationOptions {
  int64_t keep = 0;           // landmarks to keep (N); required, >= 1
  int min_per_keyframe = 30;  // landmarks per keyframe (maplab's default)
  double slack_weight = 0.0;  // lambda per missing landmark of a keyframe; 0: max score + 1
  CoverageSelectionOptions selection;

  core::Status Validate() const;
};

struct SummarizationReport {
  int64_t landmarks_before = 0;
  int64_t candidates = 0;
  int64_t kept = 0;
  int64_t removed = 0;  // of which bad_removed were bad
  int64_t bad_removed = 0;
  int64_t observations_before = 0;
  int64_t observations_after = 0;
  int64_t keyframes = 0;
  int64_t keyframes_short_possible = 0;  // see fewer than min_per_keyframe candidates at all
  int64_t keyframes_short_after = 0;     // see fewer than min(min, candidates seen) kept ones
  double greedy_objective = 0.0;
  double objective = 0.0;
  double slack_weight = 0.0;
  int partitions = 0;
  int partitions_proven_optimal = 0;
  double seconds = 0.0;
};

// `progress`, if given, counts removed landmarks.
core::Expected<SummarizationReport> SummarizeLandmarks(map::Map* map,
                                                       const SummarizationOptions& options,
                                                       core::ProgressReporter* progress = nullptr);

}  // namespace longmap::mapper
