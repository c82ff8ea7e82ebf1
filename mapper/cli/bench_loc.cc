// longmap bench-loc --synthetic: the localization engine at the paper's scale on a synthetic map
// (shared/sim/localization_benchmark.h, the same code as tests/bench/loc_bench).

#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

#include "mapper/cli/command.h"
#include "shared/sim/localization_benchmark.h"

namespace longmap::cli {

int RunBenchLoc(int argc, char** argv) {
  CLI::App app{"Builds a synthetic localization map (BRISK-like descriptors with realistic noise between "
               "observations of one landmark, keyframes along a path with realistic covisibility), saves and "
               "loads it, and times queries of ~700 keypoints on one thread (CPU time). With --baseline "
               "brute-force, the same figures for exhaustive Hamming matching + the same covisibility filter "
               "and RANSAC on the first --baseline-queries queries.",
               "longmap bench-loc"};
  sim::LocalizationBenchmarkOptions options;
  bool synthetic = false;
  bool json = false;
  std::string baseline;
  app.add_flag("--synthetic", synthetic, "benchmark on a synthetic map (the only source for now)")->required();
  app.add_option("--keyframes", options.num_keyframes, "keyframes of the map")->capture_default_str();
  app.add_option("--landmarks", options.num_landmarks, "landmarks of the map")->capture_default_str();
  app.add_option("--descriptors", options.num_descriptors, "observations (descriptors) of the map")
      ->capture_default_str();
  app.add_option("--queries", options.num_queries, "query frames")->capture_default_str();
  app.add_option("--baseline", baseline, "also run a baseline")->check(CLI::IsMember({"brute-force"}));
  app.add_option("--baseline-queries", options.baseline_queries, "queries the baseline runs")
      ->capture_default_str();
  app.add_option("--appearance-noise", options.appearance_noise,
                 "query appearance noise relative to the map's (> 1: appearance change)")
      ->capture_default_str();
  app.add_option("--max-candidates", options.localizer.retrieval.max_candidates,
                 "retrieval: candidates re-ranked per query keypoint")
      ->capture_default_str();
  app.add_option("--max-cells", options.localizer.retrieval.max_cells, "retrieval: non-empty cells visited")
      ->capture_default_str();
  app.add_option("--words-per-half", options.localizer.retrieval.words_per_half,
                 "retrieval: nearest words per half")
      ->capture_default_str();
  app.add_option("--map-file", options.map_file, "keep the localization map file here (default: temporary)");
  app.add_flag("--json", json, "print one JSON object as the last line of stdout");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  options.baseline = baseline == "brute-force";
  const auto result = sim::RunLocalizationBenchmark(options);
  if (!result.ok()) return Fail("bench-loc", result.status().ToString());
  const nlohmann::json& r = *result;
  std::printf("bench-loc: %d queries, p50 %.2f ms, p99 %.2f ms (CPU), recall %.3f, %d false positives, "
              "index %.0f MB, load %.2f s\n",
              options.num_queries, r["p50_ms"].get<double>(), r["p99_ms"].get<double>(), r["recall"].get<double>(),
              r["false_positives"].get<int>(), r["index_bytes"].get<double>() / 1e6, r.value("load_s", 0.0));
  if (r.contains("brute_force_baseline")) {
    std::printf("bench-loc: brute force on %d queries: recall %.3f (index: %.3f), p50 %.0f ms\n",
                options.baseline_queries, r["brute_force_baseline"]["recall"].get<double>(),
                r["index_engine_on_baseline_queries"]["recall"].get<double>(),
                r["brute_force_baseline"]["p50_ms"].get<double>());
  }
  if (json) {
    nlohmann::json summary = r;
    summary["command"] = "bench-loc";
    PrintJsonLine(summary);
  }
  return 0;
}

}  // namespace longmap::cli
