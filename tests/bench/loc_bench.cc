// Localization engine benchmark on a synthetic map (shared/loc/synthetic_map.h). Prints one JSON
// object on stdout; progress goes to stderr. Not run by ctest.
//
//   loc_bench [--scale paper|small] [--queries N] [--baseline-queries N] [--no-save-load]
//             [--max-candidates N] [--appearance-noise X] [--index-file PATH]
//
// paper: 21k keyframes, 435k landmarks, ~7.3M descriptors (Dymczyk et al.'s map); small: a tenth.
// Each query has 350 keypoints of mapped landmarks and 350 of unmapped structure (700 in all, as
// ROVIOLI's front end). Stage times are thread CPU time (the machine is shared, so wall time also
// counts time spent descheduled; both are printed).

#include <sys/resource.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "shared/core/time.h"
#include "shared/loc/localizer.h"
#include "shared/loc/synthetic_map.h"

namespace {

using longmap::loc::Descriptor;

class ThreadCpuClock final : public longmap::core::Clock {
 public:
  longmap::core::TimeNs NowNs() const override {
    timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<longmap::core::TimeNs>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
  }
};

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(p * (v.size() - 1) + 0.5));
  return v[i];
}

double PeakRssMb() {
  rusage usage;
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;
}

nlohmann::json Distribution(const std::vector<double>& v) {
  double mean = 0.0;
  for (double x : v) mean += x;
  return {{"p50", Percentile(v, 0.5)}, {"p99", Percentile(v, 0.99)}, {"max", Percentile(v, 1.0)},
          {"mean", v.empty() ? 0.0 : mean / v.size()}};
}

// Exhaustive Hamming k-NN over the whole database: the baseline the index is measured against.
void BruteForceMatches(const longmap::loc::LocalizationDatabase& db, std::span<const Descriptor> queries,
                       int k, std::vector<longmap::loc::IndexMatch>* matches) {
  std::vector<uint16_t> distances(db.descriptors.size());
  std::vector<std::pair<uint16_t, uint32_t>> best;
  for (uint32_t q = 0; q < queries.size(); ++q) {
    longmap::loc::HammingDistances(queries[q], db.descriptors, distances);
    best.clear();
    // Keep a running threshold so that only candidates that can enter the top k are stored.
    uint16_t threshold = 513;
    for (uint32_t i = 0; i < distances.size(); ++i) {
      if (distances[i] >= threshold) continue;
      best.emplace_back(distances[i], i);
      if (best.size() >= static_cast<size_t>(4 * k)) {
        std::nth_element(best.begin(), best.begin() + (k - 1), best.end());
        best.resize(k);
        threshold = std::max_element(best.begin(), best.end())->first;
      }
    }
    std::sort(best.begin(), best.end());
    for (size_t r = 0; r < std::min<size_t>(k, best.size()); ++r) {
      const uint32_t i = best[r].second;
      matches->push_back({q, i, db.landmark_of[i], db.keyframe_of[i], static_cast<float>(best[r].first)});
    }
  }
}

struct QueryScore {
  bool localized = false;
  bool false_positive = false;  // localized with position error > 10 m
  double position_error_m = 0.0;
  double rotation_error_deg = 0.0;
  int map_keypoints = 0;
  int map_keypoints_retrieved = 0;  // a match to the true landmark was among the k neighbours
  int inliers = 0;
  int wrong_inliers = 0;            // inlier matched to a landmark other than the true one
};

QueryScore Score(const longmap::loc::SyntheticQuery& q, const longmap::loc::LocalizationResult& r,
                 const std::vector<longmap::loc::IndexMatch>& matches) {
  QueryScore s;
  std::vector<uint8_t> retrieved(q.descriptors.size(), 0);
  for (const auto& m : matches) {
    if (q.true_landmark[m.query] == static_cast<int64_t>(m.landmark)) retrieved[m.query] = 1;
  }
  for (size_t i = 0; i < q.descriptors.size(); ++i) {
    if (q.true_landmark[i] < 0) continue;
    ++s.map_keypoints;
    s.map_keypoints_retrieved += retrieved[i];
  }
  s.localized = r.localized();
  if (s.localized) {
    s.position_error_m = longmap::core::TranslationDistance(r.T_G_C, q.T_G_C);
    s.rotation_error_deg = longmap::core::RotationDistance(r.T_G_C, q.T_G_C) * 180.0 / M_PI;
    s.false_positive = s.position_error_m > 10.0;
    s.inliers = static_cast<int>(r.inliers.size());
    for (const auto& c : r.inliers) s.wrong_inliers += q.true_landmark[c.query] != static_cast<int64_t>(c.landmark);
  }
  return s;
}

nlohmann::json Summarize(const std::vector<QueryScore>& scores) {
  int localized = 0, fp = 0, keypoints = 0, retrieved = 0, inliers = 0, wrong = 0;
  std::vector<double> position_errors, rotation_errors;
  for (const QueryScore& s : scores) {
    localized += s.localized;
    fp += s.false_positive;
    keypoints += s.map_keypoints;
    retrieved += s.map_keypoints_retrieved;
    inliers += s.inliers;
    wrong += s.wrong_inliers;
    if (s.localized) {
      position_errors.push_back(s.position_error_m);
      rotation_errors.push_back(s.rotation_error_deg);
    }
  }
  return {{"frames", scores.size()},
          {"localized", localized},
          {"recall", scores.empty() ? 0.0 : static_cast<double>(localized) / scores.size()},
          {"false_positives", fp},
          {"landmark_recall", keypoints ? static_cast<double>(retrieved) / keypoints : 0.0},
          {"median_position_error_m", Percentile(position_errors, 0.5)},
          {"max_position_error_m", Percentile(position_errors, 1.0)},
          {"median_rotation_error_deg", Percentile(rotation_errors, 0.5)},
          {"inliers", inliers},
          {"wrong_inliers", wrong}};
}

}  // namespace

int main(int argc, char** argv) {
  namespace loc = longmap::loc;
  std::string scale = "small";
  int num_queries = 200;
  int baseline_queries = -1;
  bool save_load = true;
  int max_candidates = -1;
  double appearance_noise = 1.0;
  std::string index_file = (std::filesystem::temp_directory_path() / "loc_bench_index.bin").string();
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
    else if (arg == "--queries") num_queries = std::atoi(next().c_str());
    else if (arg == "--baseline-queries") baseline_queries = std::atoi(next().c_str());
    else if (arg == "--no-save-load") save_load = false;
    else if (arg == "--max-candidates") max_candidates = std::atoi(next().c_str());
    else if (arg == "--appearance-noise") appearance_noise = std::atof(next().c_str());
    else if (arg == "--index-file") index_file = next();
    else {
      std::fprintf(stderr, "unknown argument %s\n", arg.c_str());
      return 2;
    }
  }
  loc::SyntheticMapOptions map_options;
  if (scale == "small") {
    map_options.num_keyframes = 2100;
    map_options.num_landmarks = 43500;
  } else if (scale != "paper") {
    std::fprintf(stderr, "--scale must be paper or small\n");
    return 2;
  }
  if (baseline_queries < 0) baseline_queries = scale == "paper" ? 3 : 10;
  if (num_queries < 1 || baseline_queries > num_queries) {
    std::fprintf(stderr, "--queries must be >= 1 and >= --baseline-queries\n");
    return 2;
  }
  nlohmann::json out;
  out["scale"] = scale;

  auto t = std::chrono::steady_clock::now();
  const loc::AppearanceModel model{loc::AppearanceModelOptions{}};
  const loc::SyntheticMap map = loc::GenerateSyntheticMap(map_options, model);
  const loc::LocalizationDatabase& db = map.database;
  out["map"] = {{"keyframes", db.num_keyframes}, {"landmarks", db.p_G_landmarks.size()},
                {"descriptors", db.descriptors.size()}, {"generate_s", Seconds(t)}};
  std::fprintf(stderr, "map: %zu descriptors, %zu landmarks in %.1f s\n", db.descriptors.size(),
               db.p_G_landmarks.size(), Seconds(t));

  t = std::chrono::steady_clock::now();
  auto projection = loc::DescriptorProjection::Train(db.descriptors, db.landmark_of, loc::ProjectionTrainingOptions{});
  if (!projection.ok()) {
    std::fprintf(stderr, "%s\n", projection.status().ToString().c_str());
    return 1;
  }
  out["train_projection_s"] = Seconds(t);
  std::fprintf(stderr, "projection trained in %.1f s\n", Seconds(t));

  t = std::chrono::steady_clock::now();
  auto built = loc::InvertedMultiIndex::Build(std::move(projection).value(), db, loc::MultiIndexBuildOptions{});
  if (!built.ok()) {
    std::fprintf(stderr, "%s\n", built.status().ToString().c_str());
    return 1;
  }
  loc::InvertedMultiIndex index = std::move(built).value();
  out["index"] = {{"build_s", Seconds(t)}, {"bytes", index.MemoryBytes()}, {"words", index.num_words()},
                  {"occupied_cells", index.OccupiedCellFraction()}, {"largest_cell", index.LargestCell()}};
  std::fprintf(stderr, "index built in %.1f s, %.0f MB\n", Seconds(t), index.MemoryBytes() / 1e6);
  if (save_load) {
    t = std::chrono::steady_clock::now();
    const longmap::core::Status saved = index.Save(index_file);
    if (!saved.ok()) {
      std::fprintf(stderr, "%s\n", saved.ToString().c_str());
      return 1;
    }
    out["index"]["save_s"] = Seconds(t);
    out["index"]["file_bytes"] = std::filesystem::file_size(index_file);
    index = loc::InvertedMultiIndex();
    t = std::chrono::steady_clock::now();
    auto loaded = loc::InvertedMultiIndex::Load(index_file);
    if (!loaded.ok()) {
      std::fprintf(stderr, "%s\n", loaded.status().ToString().c_str());
      return 1;
    }
    out["index"]["load_s"] = Seconds(t);
    index = std::move(loaded).value();
    std::filesystem::remove(index_file);
  }

  loc::LocalizerOptions options;
  if (max_candidates > 0) options.retrieval.max_candidates = max_candidates;
  out["options"] = {{"max_candidates", options.retrieval.max_candidates},
                    {"max_cells", options.retrieval.max_cells},
                    {"words_per_half", options.retrieval.words_per_half},
                    {"num_neighbors", loc::AutoNumNeighbors(index.size())},
                    {"appearance_noise", appearance_noise}};
  ThreadCpuClock cpu_clock;
  auto localizer = loc::Localizer::Create(&index, db.p_G_landmarks, options, &cpu_clock);
  if (!localizer.ok()) {
    std::fprintf(stderr, "%s\n", localizer.status().ToString().c_str());
    return 1;
  }

  loc::FastNormalSampler rng(2024);
  loc::SyntheticQueryOptions query_options;
  query_options.appearance_noise_scale = appearance_noise;
  std::vector<loc::SyntheticQuery> queries;
  for (int i = 0; i < num_queries; ++i) {
    const uint32_t keyframe = static_cast<uint32_t>((static_cast<uint64_t>(i) * 7919 + 13) % db.num_keyframes);
    queries.push_back(loc::GenerateSyntheticQuery(map, model, keyframe, query_options, &rng));
  }

  std::vector<double> retrieval_ms, covisibility_ms, pose_ms, total_ms, wall_ms;
  std::vector<QueryScore> scores;
  loc::MultiIndexScratch scratch;
  std::vector<loc::IndexMatch> matches;
  for (const loc::SyntheticQuery& q : queries) {
    loc::LocalizationQuery query;
    query.bearings_C = q.bearings_C;
    query.descriptors = q.descriptors;
    query.focal_length_px = map_options.focal_length_px;
    const auto start = std::chrono::steady_clock::now();
    const loc::LocalizationResult result = localizer->Localize(query);
    wall_ms.push_back(Seconds(start) * 1e3);
    retrieval_ms.push_back(result.timings.retrieval_ms);
    covisibility_ms.push_back(result.timings.covisibility_ms);
    pose_ms.push_back(result.timings.pose_ms);
    total_ms.push_back(result.timings.total_ms);
    // The same retrieval again, outside the timing, to score landmark recall.
    matches.clear();
    index.Query(q.descriptors, options.retrieval, &scratch, &matches);
    scores.push_back(Score(q, result, matches));
  }
  out["index_engine"] = Summarize(scores);
  out["index_engine"]["cpu_ms"] = {{"retrieval", Distribution(retrieval_ms)},
                                   {"covisibility", Distribution(covisibility_ms)},
                                   {"ransac", Distribution(pose_ms)},
                                   {"end_to_end", Distribution(total_ms)}};
  out["index_engine"]["wall_ms"] = Distribution(wall_ms);
  out["p50_ms"] = Percentile(total_ms, 0.5);
  out["p99_ms"] = Percentile(total_ms, 0.99);
  out["recall"] = out["index_engine"]["recall"];
  out["false_positives"] = out["index_engine"]["false_positives"];

  // Brute force + the same filter and RANSAC, on the first queries (seconds each at paper scale),
  // and the index engine's figures on the same subset.
  std::vector<QueryScore> baseline_scores, subset_scores;
  std::vector<double> baseline_ms;
  const int k = loc::AutoNumNeighbors(db.descriptors.size());
  for (int i = 0; i < baseline_queries; ++i) {
    const loc::SyntheticQuery& q = queries[i];
    const auto start = std::chrono::steady_clock::now();
    matches.clear();
    BruteForceMatches(db, q.descriptors, k, &matches);
    loc::LocalizationResult result;
    const loc::CovisibilityResult covisible = loc::FilterByCovisibility(matches, options.covisibility);
    if (covisible.accepted) {
      std::vector<Eigen::Vector3d> bearings, points;
      std::vector<uint32_t> keypoints;
      for (const auto& c : covisible.correspondences) {
        bearings.push_back(q.bearings_C[c.query]);
        points.push_back(db.p_G_landmarks[c.landmark]);
        keypoints.push_back(c.query);
      }
      loc::AbsolutePoseRansacOptions ransac = options.ransac;
      ransac.focal_length_px = map_options.focal_length_px;
      const loc::AbsolutePoseResult pose = loc::EstimateAbsolutePose(bearings, points, keypoints, ransac);
      result.status = pose.accepted() ? loc::LocalizationStatus::kLocalized : loc::LocalizationStatus::kPoseRejected;
      result.T_G_C = pose.T_G_C;
      for (uint32_t j : pose.inliers) result.inliers.push_back(covisible.correspondences[j]);
    } else {
      result.status = loc::LocalizationStatus::kCovisibilityRejected;
    }
    baseline_ms.push_back(Seconds(start) * 1e3);
    baseline_scores.push_back(Score(q, result, matches));
    subset_scores.push_back(scores[i]);
    std::fprintf(stderr, "baseline query %d/%d: %.0f ms\n", i + 1, baseline_queries, baseline_ms.back());
  }
  out["brute_force_baseline"] = Summarize(baseline_scores);
  out["brute_force_baseline"]["wall_ms"] = Distribution(baseline_ms);
  out["index_engine_on_baseline_queries"] = Summarize(subset_scores);
  out["peak_rss_mb"] = PeakRssMb();
  out["hardware_popcount"] = loc::HasHardwarePopcount();
  std::printf("%s\n", out.dump(2).c_str());
  return 0;
}
