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
#include <string>

#include "mapper/summarization/coverage_selection.h"
#include "shared/core/progress.h"
#include "shared/core/status.h"
#include "shared/map/map.h"

namespace longmap::summarization {

// What a landmark's score s_l rewards once coverage is settled (coverage comes first, see lambda).
enum class SummarizationScore {
  // maplab's: its observation count, how often it was re-observed.
  kObservations,
  // s_l = max_l' obs_l' + 1 - obs_l: with exactly N kept, maximizing sum s_l minimizes the kept
  // observations, i.e. the descriptors of the localization map (one per observation), among the
  // selections that cover the keyframes equally well. Measured on 4 x 60 s own-route sessions
  // (out/depot5, an unseen fifth session localized every 2nd frame, full map recall 0.596): at
  // 10000 of 30847 landmarks, observation count keeps 0.393 (228k descriptors) and this 0.564
  // (132k) with min_per_keyframe 150. Observation count favours long tracks (far points seen over
  // many frames) and places many sessions mapped; short tracks are the near points that pin the
  // position down, and each keyframe keeps its own.
  kFewestDescriptors,
};
const char* SummarizationScoreName(SummarizationScore score);
// "observations", "fewest_descriptors".
core::Expected<SummarizationScore> SummarizationScoreFromName(const std::string& name);

struct SummarizationOptions {
  int64_t keep = 0;           // landmarks to keep (N); required, >= 1
  int min_per_keyframe = 30;  // landmarks per keyframe (maplab's default)
  SummarizationScore score = SummarizationScore::kObservations;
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

}  // namespace longmap::summarization
