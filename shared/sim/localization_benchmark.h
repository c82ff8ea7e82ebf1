#pragma once

// The localization benchmark on a synthetic map (synthetic_map.h) at any scale, shared by
// `longmap bench-loc --synthetic` and tests/bench/loc_bench: generate the map, train the
// projection on its tracks, build the index, save and load it as a localization map file (the
// file the daemon loads, so load_s is the real figure), then time queries of ~700 keypoints
// (350 of mapped landmarks, 350 distractors) and score them against ground truth. Optionally the
// exhaustive baseline: brute-force Hamming k-NN + the same covisibility filter and RANSAC, on the
// first queries. Query stage times are thread CPU time (the machine is shared; wall time is
// printed too). Progress goes to the log (stderr).
//
// JSON (top level): p50_ms, p99_ms, recall, false_positives (position error > 10 m), index_bytes,
// file_bytes, load_s, and objects map, index, options, index_engine (with per-stage cpu_ms),
// brute_force_baseline + index_engine_on_baseline_queries (when the baseline ran),
// recall_vs_brute_force, peak_rss_mb.

#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "shared/core/status.h"
#include "shared/loc/localizer.h"
#include "shared/sim/synthetic_map.h"

namespace longmap::sim {

struct LocalizationBenchmarkOptions {
  int num_keyframes = 21000;       // paper: 21k keyframes
  int num_landmarks = 435000;      // paper: 435k landmarks
  int64_t num_descriptors = 7300000;  // paper: 7.3M; sets the mean observations per landmark
  int num_queries = 500;
  bool baseline = false;           // also run the brute-force baseline
  int baseline_queries = 20;       // ... on this many of the queries (seconds each at paper scale)
  double appearance_noise = 1.0;   // > 1: appearance change between mapping and query
  bool save_load = true;           // round-trip the localization map through a file
  std::string map_file;            // where; empty: a temporary file, removed afterwards
  loc::LocalizerOptions localizer;  // retrieval, covisibility and RANSAC settings under test
  uint64_t seed = 11;              // map geometry and appearance

  core::Status Validate() const;
};

core::Expected<nlohmann::json> RunLocalizationBenchmark(const LocalizationBenchmarkOptions& options);

}  // namespace longmap::sim
