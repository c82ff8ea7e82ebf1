#include "mapper/summarization/landmark_summarization.h"

#include <algorithm>
#include <string>
#include <unordered_map>
#include <vector>

#include "shared/core/time.h"

namespace longmap::summarization {

const char* SummarizationScoreName(SummarizationScore score) {
  switch (score) {
    case SummarizationScore::kObservations: return "observations";
    case SummarizationScore::kFewestDescriptors: return "fewest_descriptors";
  }
  return "?";
}

core::Expected<SummarizationScore> SummarizationScoreFromName(const std::string& name) {
  for (const SummarizationScore s : {SummarizationScore::kObservations, SummarizationScore::kFewestDescriptors}) {
    if (name == SummarizationScoreName(s)) return s;
  }
  return core::InvalidArgument("summarize score: expected observations or fewest_descriptors, got '" +
                               name + "'");
}

core::Status SummarizationOptions::Validate() const {
  if (keep < 1) {
    return core::InvalidArgument("summarize option keep: expected >= 1, got " +
                                 std::to_string(keep));
  }
  if (min_per_keyframe < 0) {
    return core::InvalidArgument("summarize option min_per_keyframe: expected >= 0, got " +
                                 std::to_string(min_per_keyframe));
  }
  if (!(slack_weight >= 0.0)) {
    return core::InvalidArgument("summarize option slack_weight: expected >= 0, got " +
                                 std::to_string(slack_weight));
  }
  return selection.Validate();
}

core::Expected<SummarizationReport> SummarizeLandmarks(map::Map* map,
                                                       const SummarizationOptions& options,
                                                       core::ProgressReporter* progress) {
  LONGMAP_CHECK(map != nullptr, "SummarizeLandmarks: null map");
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  const core::TimeNs start_ns = core::MonotonicClock::Instance().NowNs();
  SummarizationReport report;
  report.landmarks_before = static_cast<int64_t>(map->num_landmarks());
  report.observations_before = static_cast<int64_t>(map->num_observations());

  // Candidates, sorted by id so that the problem (and ties) do not depend on hash order.
  std::vector<map::LandmarkId> candidates, bad;
  for (const auto& [id, landmark] : map->landmarks()) {
    if (landmark.quality == map::LandmarkQuality::kBad || landmark.observations.empty()) {
      bad.push_back(id);
    } else {
      candidates.push_back(id);
    }
  }
  std::sort(candidates.begin(), candidates.end());
  std::unordered_map<map::LandmarkId, int> index;
  index.reserve(candidates.size());
  CoverageProblem problem;
  problem.scores.reserve(candidates.size());
  size_t max_observations = 0;
  for (size_t i = 0; i < candidates.size(); ++i) {
    index.emplace(candidates[i], static_cast<int>(i));
    const size_t observations = map->landmark(candidates[i]).observations.size();
    max_observations = std::max(max_observations, observations);
    problem.scores.push_back(static_cast<double>(observations));
  }
  if (options.score == SummarizationScore::kFewestDescriptors) {
    for (double& s : problem.scores) s = static_cast<double>(max_observations + 1) - s;
  }
  report.candidates = static_cast<int64_t>(candidates.size());

  // Keyframes in mission and time order (the partitions follow it).
  for (const map::MissionId& mission : map->mission_ids()) {
    for (const map::VertexId& v : map->MissionVertices(mission)) {
      std::vector<int> seen;
      for (const map::VisualFrame& frame : map->vertex(v).frames) {
        for (const map::LandmarkId& l : frame.landmark_ids) {
          if (!l.valid()) continue;
          const auto it = index.find(l);
          if (it != index.end()) seen.push_back(it->second);
        }
      }
      std::sort(seen.begin(), seen.end());
      seen.erase(std::unique(seen.begin(), seen.end()), seen.end());
      const int required = std::min(options.min_per_keyframe, static_cast<int>(seen.size()));
      report.keyframes_short_possible +=
          static_cast<int>(seen.size()) < options.min_per_keyframe ? 1 : 0;
      problem.required.push_back(required);
      problem.keyframe_landmarks.push_back(std::move(seen));
    }
  }
  report.keyframes = static_cast<int64_t>(problem.required.size());

  double lambda = options.slack_weight;
  if (lambda == 0.0) {
    lambda = 1.0 + (problem.scores.empty()
                        ? 0.0
                        : *std::max_element(problem.scores.begin(), problem.scores.end()));
  }
  report.slack_weight = lambda;
  LONGMAP_ASSIGN_OR_RETURN(const CoverageSelection selection,
                           SelectLandmarks(problem, options.keep, lambda, options.selection));
  report.greedy_objective = selection.greedy_objective;
  report.objective = selection.objective;
  report.partitions = selection.partitions;
  report.partitions_proven_optimal = selection.partitions_proven_optimal;
  for (size_t k = 0; k < problem.required.size(); ++k) {
    int covered = 0;
    for (const int l : problem.keyframe_landmarks[k]) covered += selection.selected[l];
    report.keyframes_short_after += covered < problem.required[k] ? 1 : 0;
  }

  for (size_t i = 0; i < candidates.size(); ++i) {
    if (selection.selected[i]) {
      ++report.kept;
      continue;
    }
    LONGMAP_RETURN_IF_ERROR(map->RemoveLandmark(candidates[i]));
    ++report.removed;
    if (progress != nullptr) progress->Add();
  }
  for (const map::LandmarkId& id : bad) {
    LONGMAP_RETURN_IF_ERROR(map->RemoveLandmark(id));
    ++report.removed;
    ++report.bad_removed;
    if (progress != nullptr) progress->Add();
  }
  report.observations_after = static_cast<int64_t>(map->num_observations());
  report.seconds = core::NsToSeconds(core::MonotonicClock::Instance().NowNs() - start_ns);
  return report;
}

}  // namespace longmap::summarization
