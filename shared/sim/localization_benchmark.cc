#include "shared/sim/localization_benchmark.h"

#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <vector>

#include "shared/core/log.h"
#include "shared/core/resource_usage.h"
#include "shared/core/time.h"
#include "shared/loc/localization_map.h"
#include "shared/loc/thread_cpu_clock.h"

namespace longmap::sim {
namespace {

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

nlohmann::json Distribution(const std::vector<double>& v) {
  double mean = 0.0;
  for (double x : v) mean += x;
  return {{"p50", core::Percentile(v, 0.5)}, {"p99", core::Percentile(v, 0.99)}, {"max", core::Percentile(v, 1.0)},
          {"mean", v.empty() ? 0.0 : mean / v.size()}};
}

// Exhaustive Hamming k-NN over the whole database: the baseline the index is measured against.
void BruteForceMatches(const loc::LocalizationDatabase& db, std::span<const loc::Descriptor> queries, int k,
                       std::vector<loc::IndexMatch>* matches) {
  std::vector<uint16_t> distances(db.descriptors.size());
  std::vector<std::pair<uint16_t, uint32_t>> best;
  for (uint32_t q = 0; q < queries.size(); ++q) {
    loc::HammingDistances(queries[q], db.descriptors, distances);
    best.clear();
    // A running threshold, so that only candidates that can enter the top k are stored.
    uint16_t threshold = loc::kDescriptorBits + 1;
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
  int wrong_inliers = 0;  // inlier matched to a landmark other than the true one
};

QueryScore Score(const SyntheticQuery& q, const loc::LocalizationResult& r, const std::vector<loc::IndexMatch>& matches) {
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
    s.position_error_m = core::TranslationDistance(r.T_G_C, q.T_G_C);
    s.rotation_error_deg = core::RotationDistance(r.T_G_C, q.T_G_C) * 180.0 / M_PI;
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
          {"median_position_error_m", core::Percentile(position_errors, 0.5)},
          {"max_position_error_m", core::Percentile(position_errors, 1.0)},
          {"median_rotation_error_deg", core::Percentile(rotation_errors, 0.5)},
          {"inliers", inliers},
          {"wrong_inliers", wrong}};
}

// The baseline: brute-force matches, then the same filter and RANSAC as the localizer.
loc::LocalizationResult LocalizeBruteForce(const SyntheticMap& map, const SyntheticQuery& q, const loc::LocalizerOptions& options,
                                      std::vector<loc::IndexMatch>* matches) {
  const loc::LocalizationDatabase& db = map.database;
  matches->clear();
  BruteForceMatches(db, q.descriptors, loc::AutoNumNeighbors(db.descriptors.size()), matches);
  loc::LocalizationResult result;
  const loc::CovisibilityResult covisible = loc::FilterByCovisibility(*matches, options.covisibility);
  if (!covisible.accepted) {
    result.status = loc::LocalizationStatus::kCovisibilityRejected;
    return result;
  }
  std::vector<Eigen::Vector3d> bearings, points;
  std::vector<uint32_t> keypoints;
  for (const auto& c : covisible.correspondences) {
    bearings.push_back(q.bearings_C[c.query]);
    points.push_back(db.p_G_landmarks[c.landmark]);
    keypoints.push_back(c.query);
  }
  loc::AbsolutePoseRansacOptions ransac = options.ransac;
  ransac.focal_length_px = map.options.focal_length_px;
  const loc::AbsolutePoseResult pose = loc::EstimateAbsolutePose(bearings, points, keypoints, ransac);
  result.status = pose.accepted() ? loc::LocalizationStatus::kLocalized : loc::LocalizationStatus::kPoseRejected;
  result.T_G_C = pose.T_G_C;
  for (uint32_t j : pose.inliers) result.inliers.push_back(covisible.correspondences[j]);
  return result;
}

}  // namespace

core::Status LocalizationBenchmarkOptions::Validate() const {
  if (num_keyframes < 10 || num_landmarks < 100) {
    return core::InvalidArgument("bench-loc: --keyframes must be >= 10 and --landmarks >= 100");
  }
  const SyntheticMapOptions defaults;
  if (num_descriptors < static_cast<int64_t>(num_landmarks) * defaults.min_observations) {
    return core::InvalidArgument("bench-loc: --descriptors must be >= " + std::to_string(defaults.min_observations) +
                                 " x --landmarks (every landmark has at least that many observations), got " +
                                 std::to_string(num_descriptors));
  }
  if (num_queries < 1 || baseline_queries < 0 || (baseline && baseline_queries > num_queries)) {
    return core::InvalidArgument("bench-loc: --queries must be >= 1 and >= --baseline-queries");
  }
  if (!(appearance_noise > 0.0) || !std::isfinite(appearance_noise)) {
    return core::InvalidArgument("bench-loc: --appearance-noise must be > 0");
  }
  return localizer.Validate();
}

core::Expected<nlohmann::json> RunLocalizationBenchmark(const LocalizationBenchmarkOptions& options) {
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  nlohmann::json out;
  SyntheticMapOptions map_options;
  map_options.num_keyframes = options.num_keyframes;
  map_options.num_landmarks = options.num_landmarks;
  map_options.extra_observations_mean =
      static_cast<double>(options.num_descriptors) / options.num_landmarks - map_options.min_observations;
  map_options.seed = options.seed;

  auto t = std::chrono::steady_clock::now();
  const AppearanceModel model{AppearanceModelOptions{}};
  SyntheticMap map = GenerateSyntheticMap(map_options, model);
  const loc::LocalizationDatabase& db = map.database;
  out["map"] = {{"keyframes", db.num_keyframes}, {"landmarks", db.p_G_landmarks.size()},
                {"descriptors", db.descriptors.size()}, {"generate_s", Seconds(t)}};
  LONGMAP_LOG_INFO("bench-loc: map of {} descriptors, {} landmarks, {} keyframes in {:.1f} s", db.descriptors.size(),
                   db.p_G_landmarks.size(), db.num_keyframes, Seconds(t));

  t = std::chrono::steady_clock::now();
  LONGMAP_ASSIGN_OR_RETURN(loc::DescriptorProjection projection,
                           loc::DescriptorProjection::Train(db.descriptors, db.landmark_of, loc::ProjectionTrainingOptions{}));
  out["train_projection_s"] = Seconds(t);
  LONGMAP_LOG_INFO("bench-loc: projection trained in {:.1f} s", Seconds(t));

  t = std::chrono::steady_clock::now();
  // The export's vocabulary rule (localization_map.h): 1000 words, fewer for small maps.
  loc::MultiIndexBuildOptions build;
  build.num_words = std::min(build.num_words, std::max(8, static_cast<int>(std::sqrt(db.descriptors.size()))));
  LONGMAP_ASSIGN_OR_RETURN(loc::InvertedMultiIndex index, loc::InvertedMultiIndex::Build(std::move(projection), db, build));
  out["index"] = {{"build_s", Seconds(t)}, {"bytes", index.MemoryBytes()}, {"words", index.num_words()},
                  {"occupied_cells", index.OccupiedCellFraction()}, {"largest_cell", index.LargestCell()}};
  out["index_bytes"] = index.MemoryBytes();
  LONGMAP_LOG_INFO("bench-loc: index built in {:.1f} s, {:.0f} MB", Seconds(t), index.MemoryBytes() / 1e6);
  std::vector<loc::LocalizationKeyframe> keyframes(db.num_keyframes);
  for (size_t k = 0; k < keyframes.size(); ++k) keyframes[k].T_G_I = map.T_G_C_keyframes[k];
  std::vector<map::LandmarkId> landmark_ids(db.p_G_landmarks.size());
  for (size_t l = 0; l < landmark_ids.size(); ++l) landmark_ids[l] = map::LandmarkId(1, l + 1);
  LONGMAP_ASSIGN_OR_RETURN(loc::LocalizationMap loc_map, loc::LocalizationMap::FromParts(std::move(index), db.p_G_landmarks,
                                                                              std::move(landmark_ids), std::move(keyframes)));
  if (options.save_load) {
    const std::string path = !options.map_file.empty()
                                 ? options.map_file
                                 : (std::filesystem::temp_directory_path() /
                                    ("longmap_bench_loc_" + std::to_string(::getpid()) + ".loc")).string();
    t = std::chrono::steady_clock::now();
    LONGMAP_RETURN_IF_ERROR(loc::SaveLocalizationMap(loc_map, path));
    out["index"]["save_s"] = Seconds(t);
    out["file_bytes"] = std::filesystem::file_size(path);
    loc_map = loc::LocalizationMap();
    t = std::chrono::steady_clock::now();
    core::Expected<loc::LocalizationMap> loaded = loc::LoadLocalizationMap(path);
    out["load_s"] = Seconds(t);
    if (options.map_file.empty()) std::filesystem::remove(path);
    if (!loaded.ok()) return loaded.status();
    loc_map = std::move(loaded).value();
    LONGMAP_LOG_INFO("bench-loc: localization map saved and loaded in {:.2f} s", out["load_s"].get<double>());
  }

  const loc::LocalizerOptions& localizer_options = options.localizer;
  out["options"] = {{"max_candidates", localizer_options.retrieval.max_candidates},
                    {"max_cells", localizer_options.retrieval.max_cells},
                    {"words_per_half", localizer_options.retrieval.words_per_half},
                    {"num_neighbors", loc::AutoNumNeighbors(loc_map.num_observations())},
                    {"appearance_noise", options.appearance_noise}};
  loc::ThreadCpuClock cpu_clock;
  LONGMAP_ASSIGN_OR_RETURN(loc::Localizer localizer, loc::Localizer::Create(&loc_map.index(), loc_map.p_G_landmarks(),
                                                                  localizer_options, &cpu_clock));

  FastNormalSampler rng(2024);
  SyntheticQueryOptions query_options;
  query_options.appearance_noise_scale = options.appearance_noise;
  std::vector<SyntheticQuery> queries;
  for (int i = 0; i < options.num_queries; ++i) {
    const uint32_t keyframe = static_cast<uint32_t>((static_cast<uint64_t>(i) * 7919 + 13) % db.num_keyframes);
    queries.push_back(GenerateSyntheticQuery(map, model, keyframe, query_options, &rng));
  }

  std::vector<double> retrieval_ms, covisibility_ms, pose_ms, total_ms, wall_ms;
  std::vector<QueryScore> scores;
  loc::MultiIndexScratch scratch;
  std::vector<loc::IndexMatch> matches;
  for (const SyntheticQuery& q : queries) {
    loc::LocalizationQuery query;
    query.bearings_C = q.bearings_C;
    query.descriptors = q.descriptors;
    query.focal_length_px = map_options.focal_length_px;
    const auto start = std::chrono::steady_clock::now();
    const loc::LocalizationResult result = localizer.Localize(query);
    wall_ms.push_back(Seconds(start) * 1e3);
    retrieval_ms.push_back(result.timings.retrieval_ms);
    covisibility_ms.push_back(result.timings.covisibility_ms);
    pose_ms.push_back(result.timings.pose_ms);
    total_ms.push_back(result.timings.total_ms);
    // The same retrieval again, outside the timing, to score landmark recall.
    matches.clear();
    loc_map.index().Query(q.descriptors, localizer_options.retrieval, &scratch, &matches);
    scores.push_back(Score(q, result, matches));
  }
  out["index_engine"] = Summarize(scores);
  out["index_engine"]["cpu_ms"] = {{"retrieval", Distribution(retrieval_ms)},
                                   {"covisibility", Distribution(covisibility_ms)},
                                   {"ransac", Distribution(pose_ms)},
                                   {"end_to_end", Distribution(total_ms)}};
  out["index_engine"]["wall_ms"] = Distribution(wall_ms);
  out["p50_ms"] = core::Percentile(total_ms, 0.5);
  out["p99_ms"] = core::Percentile(total_ms, 0.99);
  out["recall"] = out["index_engine"]["recall"];
  out["false_positives"] = out["index_engine"]["false_positives"];

  if (options.baseline) {
    std::vector<QueryScore> baseline_scores, subset_scores;
    std::vector<double> baseline_ms;
    for (int i = 0; i < options.baseline_queries; ++i) {
      const auto start = std::chrono::steady_clock::now();
      const loc::LocalizationResult result = LocalizeBruteForce(map, queries[i], localizer_options, &matches);
      baseline_ms.push_back(Seconds(start) * 1e3);
      baseline_scores.push_back(Score(queries[i], result, matches));
      subset_scores.push_back(scores[i]);
      LONGMAP_LOG_INFO("bench-loc: baseline query {}/{}: {:.0f} ms", i + 1, options.baseline_queries,
                       baseline_ms.back());
    }
    out["brute_force_baseline"] = Summarize(baseline_scores);
    out["brute_force_baseline"]["wall_ms"] = Distribution(baseline_ms);
    out["brute_force_baseline"]["p50_ms"] = core::Percentile(baseline_ms, 0.5);
    out["brute_force_baseline"]["p99_ms"] = core::Percentile(baseline_ms, 0.99);
    out["index_engine_on_baseline_queries"] = Summarize(subset_scores);
    const double base_recall = out["brute_force_baseline"]["recall"].get<double>();
    const double engine_recall = out["index_engine_on_baseline_queries"]["recall"].get<double>();
    out["recall_vs_brute_force"] = base_recall > 0.0 ? engine_recall / base_recall : 0.0;
  }
  out["peak_rss_mb"] = core::PeakRssMb();
  out["hardware_popcount"] = loc::HasHardwarePopcount();
  return out;
}

}  // namespace longmap::sim
