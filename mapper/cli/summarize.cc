// longmap summarize MAP -o OUT --keep N: landmark summarization for localization
// (mapper/summarization/landmark_summarization.h).

#include <cstdio>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "mapper/cli/command.h"
#include "mapper/cli/command_line.h"
#include "mapper/cli/map_io.h"
#include "mapper/summarization/landmark_summarization.h"
#include "shared/core/progress.h"

namespace longmap::cli {

int RunSummarize(int argc, char** argv) {
  CLI::App app{
      "Keeps the N landmarks most useful for localization (--score: observations, maplab's, or "
      "fewest_descriptors) "
      "such that every keyframe still sees at least --min-per-keyframe of them where it "
      "saw that many: the ILP of Dymczyk et al. 2015 with penalized coverage slack, "
      "solved by a lazy greedy and then exactly by CBC on partitions of "
      "--partition-size landmarks. Bad landmarks are removed as well.",
      "longmap summarize"};
  std::string path, out;
  bool json = false;
  summarization::SummarizationOptions options;
  app.add_option("map", path, "input map file")->required();
  app.add_option("-o,--output", out, "output map file")->required();
  app.add_option("--keep", options.keep, "landmarks to keep")->required();
  app.add_option("--min-per-keyframe", options.min_per_keyframe, "landmarks every keyframe keeps")
      ->capture_default_str();
  std::string score = summarization::SummarizationScoreName(options.score);
  app.add_option("--score", score,
                 "what decides once coverage is met: observations (maplab) or fewest_descriptors")
      ->capture_default_str();
  app.add_option("--slack-weight", options.slack_weight,
                 "penalty per landmark a keyframe misses; 0: max score + 1 (coverage first)")
      ->capture_default_str();
  app.add_option("--partition-size", options.selection.partition_size, "landmarks per exact ILP")
      ->capture_default_str();
  app.add_option("--seconds-per-partition", options.selection.seconds_per_partition,
                 "CBC time limit per partition, s")
      ->capture_default_str();
  app.add_option("--max-seconds", options.selection.max_seconds,
                 "CBC time budget for all partitions, s")
      ->capture_default_str();
  bool greedy = false;
  app.add_flag("--greedy", greedy, "greedy selection only, no ILP");
  AddJsonFlag(&app, &json);
  if (const std::optional<int> exit_code = ParseCommandLine(&app, argc, argv)) return *exit_code;
  options.selection.exact = !greedy;
  const core::Expected<summarization::SummarizationScore> parsed_score =
      summarization::SummarizationScoreFromName(score);
  if (!parsed_score.ok()) return Fail("summarize", parsed_score.status().ToString());
  options.score = *parsed_score;
  if (const core::Status valid = options.Validate(); !valid.ok())
    return Fail("summarize", valid.ToString());
  core::Expected<map::Map> map = LoadMapWithProgress(path);
  if (!map.ok()) return Fail("summarize", map.status().ToString());
  core::ProgressOptions progress_options;
  progress_options.label = "removed landmarks";
  core::ProgressReporter progress(progress_options);
  const auto report = summarization::SummarizeLandmarks(&*map, options, &progress);
  progress.Finish();
  if (!report.ok()) return Fail("summarize", path + ": " + report.status().ToString());
  if (const core::Status saved = SaveMapWithProgress(*map, out); !saved.ok()) {
    return Fail("summarize", saved.ToString());
  }
  std::printf(
      "%s -> %s: kept %ld of %ld landmarks (%ld candidates, %ld bad removed); %ld of %ld "
      "keyframes below %d kept landmarks (%ld saw fewer to begin with); objective %.1f "
      "(greedy %.1f), %d/%d partitions proven optimal, %.2f s\n",
      path.c_str(), out.c_str(), report->kept, report->landmarks_before, report->candidates,
      report->bad_removed, report->keyframes_short_after, report->keyframes,
      options.min_per_keyframe, report->keyframes_short_possible, report->objective,
      report->greedy_objective, report->partitions_proven_optimal, report->partitions,
      report->seconds);
  if (json) {
    PrintJsonLine({{"command", "summarize"},
                   {"map", path},
                   {"output", out},
                   {"landmarks_before", report->landmarks_before},
                   {"candidates", report->candidates},
                   {"kept", report->kept},
                   {"removed", report->removed},
                   {"bad_removed", report->bad_removed},
                   {"observations_before", report->observations_before},
                   {"observations_after", report->observations_after},
                   {"keyframes", report->keyframes},
                   {"keyframes_short_possible", report->keyframes_short_possible},
                   {"keyframes_short_after", report->keyframes_short_after},
                   {"objective", report->objective},
                   {"greedy_objective", report->greedy_objective},
                   {"slack_weight", report->slack_weight},
                   {"partitions", report->partitions},
                   {"partitions_proven_optimal", report->partitions_proven_optimal},
                   {"seconds", report->seconds},
                   {"after", StatisticsJson(map::ComputeStatistics(*map))}});
  }
  return 0;
}

}  // namespace longmap::cli
