// Localization engine benchmark on a synthetic map: a thin shell over
// sim::RunLocalizationBenchmark (shared/sim/localization_benchmark.h), the code that
// `longmap bench-loc --synthetic` runs too. Prints one JSON object on stdout; progress goes to
// stderr. Not run by ctest.
//
//   loc_bench [--scale paper|small] [--queries N] [--baseline-queries N] [--no-save-load]
//             [--max-candidates N] [--appearance-noise X] [--index-file PATH]
//
// paper: 21k keyframes, 435k landmarks, ~7.3M descriptors (Dymczyk et al.'s map); small: a tenth.

#include <cstdio>
#include <cstdlib>
#include <string>

#include "shared/sim/localization_benchmark.h"

int main(int argc, char** argv) {
  namespace sim = longmap::sim;
  sim::LocalizationBenchmarkOptions options;
  options.num_queries = 200;
  std::string scale = "small";
  int baseline_queries = -1;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n", arg.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (arg == "--scale") scale = next();
    else if (arg == "--queries") options.num_queries = std::atoi(next().c_str());
    else if (arg == "--baseline-queries") baseline_queries = std::atoi(next().c_str());
    else if (arg == "--no-save-load") options.save_load = false;
    else if (arg == "--max-candidates") options.localizer.retrieval.max_candidates = std::atoi(next().c_str());
    else if (arg == "--appearance-noise") options.appearance_noise = std::atof(next().c_str());
    else if (arg == "--index-file") options.map_file = next();
    else {
      std::fprintf(stderr, "unknown argument %s\n", arg.c_str());
      return 2;
    }
  }
  if (scale == "small") {
    options.num_keyframes /= 10;
    options.num_landmarks /= 10;
    options.num_descriptors /= 10;
  } else if (scale != "paper") {
    std::fprintf(stderr, "--scale must be paper or small\n");
    return 2;
  }
  options.baseline = true;
  options.baseline_queries = baseline_queries >= 0 ? baseline_queries : (scale == "paper" ? 3 : 10);
  const auto result = sim::RunLocalizationBenchmark(options);
  if (!result.ok()) {
    std::fprintf(stderr, "%s\n", result.status().ToString().c_str());
    return 1;
  }
  std::printf("%s\n", result->dump(2).c_str());
  return 0;
}
