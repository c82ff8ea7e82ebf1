#include "shared/loc/covisibility_filter.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "shared/core/union_find.h"

namespace longmap::loc {
namespace {

// Dense 0..n-1 ranks of the distinct values of `values`, and the rank of each value.
std::vector<uint32_t> Compress(std::vector<uint32_t> values, std::vector<uint32_t>* rank_of) {
  std::vector<uint32_t> distinct = values;
  std::sort(distinct.begin(), distinct.end());
  distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
  rank_of->resize(values.size());
  for (size_t i = 0; i < values.size(); ++i) {
    (*rank_of)[i] = static_cast<uint32_t>(
        std::lower_bound(distinct.begin(), distinct.end(), values[i]) - distinct.begin());
  }
  return distinct;
}

}  // namespace

core::Status CovisibilityOptions::Validate() const {
  if (!(keyframe_fraction > 0.0 && keyframe_fraction <= 1.0)) {
    return core::InvalidArgument("covisibility: keyframe_fraction must be in (0, 1], got " +
                                 std::to_string(keyframe_fraction));
  }
  if (min_keyframes < 1 || min_component_matches < 0) {
    return core::InvalidArgument("covisibility: min_keyframes must be >= 1 and "
                                 "min_component_matches >= 0");
  }
  return core::Status::Ok();
}

CovisibilityResult FilterByCovisibility(std::span<const IndexMatch> matches,
                                        const CovisibilityOptions& options) {
  LONGMAP_CHECK(options.Validate().ok(), options.Validate().ToString());
  CovisibilityResult result;
  result.num_matches = static_cast<int>(matches.size());
  if (matches.empty()) return result;

  // 1. Score keyframes.
  std::vector<uint32_t> keyframe_rank;
  {
    std::vector<uint32_t> keyframes(matches.size());
    for (size_t m = 0; m < matches.size(); ++m) keyframes[m] = matches[m].keyframe;
    result.num_keyframes = static_cast<int>(Compress(std::move(keyframes), &keyframe_rank).size());
  }
  std::vector<int> score(static_cast<size_t>(result.num_keyframes), 0);
  for (uint32_t r : keyframe_rank) ++score[r];

  // 2. Keep the best fraction; ties broken by keyframe rank so the result is deterministic.
  std::vector<uint32_t> by_score(score.size());
  std::iota(by_score.begin(), by_score.end(), 0u);
  std::sort(by_score.begin(), by_score.end(), [&](uint32_t a, uint32_t b) {
    return score[a] != score[b] ? score[a] > score[b] : a < b;
  });
  const int keep = std::min<int>(
      result.num_keyframes,
      std::max(options.min_keyframes,
               static_cast<int>(std::ceil(options.keyframe_fraction * result.num_keyframes))));
  result.num_kept_keyframes = keep;
  std::vector<uint8_t> kept(score.size(), 0);
  for (int i = 0; i < keep; ++i) kept[by_score[i]] = 1;

  std::vector<uint32_t> survivors;
  for (size_t m = 0; m < matches.size(); ++m) {
    if (kept[keyframe_rank[m]]) survivors.push_back(static_cast<uint32_t>(m));
  }

  // 3. Components over keyframe nodes [0, K) and landmark nodes [K, K + L).
  std::vector<uint32_t> landmark_rank;
  std::vector<uint32_t> landmarks(survivors.size());
  for (size_t s = 0; s < survivors.size(); ++s) landmarks[s] = matches[survivors[s]].landmark;
  const size_t num_landmarks = Compress(std::move(landmarks), &landmark_rank).size();
  const uint32_t k_nodes = static_cast<uint32_t>(result.num_keyframes);
  // A component is labelled by its smallest node, so the tie-break below is deterministic.
  core::UnionFind components(k_nodes + num_landmarks);
  for (size_t s = 0; s < survivors.size(); ++s) {
    components.Union(keyframe_rank[survivors[s]], k_nodes + landmark_rank[s]);
  }
  std::vector<int> component_size(k_nodes + num_landmarks, 0);
  for (size_t s = 0; s < survivors.size(); ++s) {
    ++component_size[components.Smallest(keyframe_rank[survivors[s]])];
  }
  uint32_t best = 0;
  for (uint32_t c = 0; c < component_size.size(); ++c) {
    if (component_size[c] > 0) ++result.num_components;
    if (component_size[c] > component_size[best]) best = c;
  }
  result.largest_component_matches = component_size[best];
  if (result.largest_component_matches <= options.min_component_matches) return result;
  result.accepted = true;

  // 4. Unique (query, landmark), smallest distance first.
  for (size_t s = 0; s < survivors.size(); ++s) {
    if (components.Smallest(keyframe_rank[survivors[s]]) != best) continue;
    const IndexMatch& m = matches[survivors[s]];
    result.correspondences.push_back({m.query, m.landmark, m.distance});
  }
  auto& c = result.correspondences;
  std::sort(c.begin(), c.end(), [](const Correspondence& a, const Correspondence& b) {
    if (a.query != b.query) return a.query < b.query;
    if (a.landmark != b.landmark) return a.landmark < b.landmark;
    return a.distance < b.distance;
  });
  c.erase(std::unique(c.begin(), c.end(),
                      [](const Correspondence& a, const Correspondence& b) {
                        return a.query == b.query && a.landmark == b.landmark;
                      }),
          c.end());
  return result;
}

}  // namespace longmap::loc
