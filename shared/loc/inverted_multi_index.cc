#include "shared/loc/inverted_multi_index.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <functional>


namespace longmap::loc {
namespace {

constexpr core::ContainerFormat kFormat{"multi-index", "LMIMI\0\0\0", 2};
constexpr int kMaxWords = kMaxCodebookWords;  // K^2 cells must fit uint32 offsets comfortably
constexpr int kMaxWordsPerHalf = 256;    // the heap packs word ranks in 16 bits

// Heap key: the cost's float bits (order-preserving for non-negative floats) above the two ranks,
// so the smallest uint64 is the cheapest cell and ties break by rank.
uint64_t PackCell(float cost, int i, int j) {
  return (static_cast<uint64_t>(std::bit_cast<uint32_t>(cost)) << 32) |
         (static_cast<uint64_t>(i) << 16) | static_cast<uint64_t>(j);
}

bool AllFinite(std::span<const float> values) {
  // A float is inf or NaN iff its exponent bits are all ones; adding one to the exponent field
  // then carries into the sign bit. Branch-free integer OR, so it vectorizes (73M floats at
  // paper scale).
  uint32_t bad = 0;
  for (float v : values) bad |= ((std::bit_cast<uint32_t>(v) & 0x7F800000u) + 0x00800000u) & 0x80000000u;
  return bad == 0;
}

core::Status CheckCellOffsets(std::span<const uint32_t> offsets, uint64_t num_entries) {
  if (offsets.front() != 0 || offsets.back() != num_entries) {
    return core::Corrupt("must start at 0 and end at the entry count " + std::to_string(num_entries));
  }
  for (size_t c = 0; c + 1 < offsets.size(); ++c) {
    if (offsets[c + 1] < offsets[c]) return core::Corrupt("decreasing at cell " + std::to_string(c));
  }
  return core::Status::Ok();
}

}  // namespace

core::Status MultiIndexBuildOptions::Validate() const {
  if (num_words < 1 || num_words > kMaxWords) {
    return core::InvalidArgument("multi-index: num_words must be in [1, 4096], got " +
                                 std::to_string(num_words));
  }
  if (max_training_points < num_words) {
    return core::InvalidArgument("multi-index: max_training_points (" +
                                 std::to_string(max_training_points) +
                                 ") must be >= num_words (" + std::to_string(num_words) + ")");
  }
  if (kmeans_iterations < 1) {
    return core::InvalidArgument("multi-index: kmeans_iterations must be >= 1");
  }
  return core::Status::Ok();
}

const char* CandidateRankingName(CandidateRanking ranking) {
  switch (ranking) {
    case CandidateRanking::kHamming: return "hamming";
    case CandidateRanking::kProjectedL2: return "projected_l2";
  }
  return "unknown";
}

core::Expected<CandidateRanking> CandidateRankingFromName(const std::string& name) {
  for (CandidateRanking ranking : {CandidateRanking::kHamming, CandidateRanking::kProjectedL2}) {
    if (name == CandidateRankingName(ranking)) return ranking;
  }
  return core::InvalidArgument("candidate ranking must be 'hamming' or 'projected_l2', got '" +
                               name + "'");
}

core::Status MultiIndexQueryOptions::Validate() const {
  if (num_neighbors == 0 || num_neighbors < -1) {
    return core::InvalidArgument("multi-index query: num_neighbors must be -1 (auto) or >= 1, got " +
                                 std::to_string(num_neighbors));
  }
  if (words_per_half < 1 || words_per_half > kMaxWordsPerHalf) {
    return core::InvalidArgument("multi-index query: words_per_half must be in [1, 256], got " +
                                 std::to_string(words_per_half));
  }
  if (max_cells < 1 || max_candidates < 1) {
    return core::InvalidArgument("multi-index query: max_cells and max_candidates must be >= 1");
  }
  if (max_hamming_distance < 0 || max_hamming_distance > kDescriptorBits) {
    return core::InvalidArgument("multi-index query: max_hamming_distance must be in [0, 512]");
  }
  return core::Status::Ok();
}

core::Expected<InvertedMultiIndex> InvertedMultiIndex::Build(DescriptorProjection projection,
                                                             const LocalizationDatabase& database,
                                                             const MultiIndexBuildOptions& options) {
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  LONGMAP_RETURN_IF_ERROR(database.Validate());
  const int dim = projection.dimension();
  if (dim < 2) return core::InvalidArgument("multi-index: the projection needs >= 2 dimensions");
  const size_t n = database.num_observations();
  if (n < static_cast<size_t>(options.num_words)) {
    return core::InvalidArgument("multi-index: " + std::to_string(n) + " observations for " +
                                 std::to_string(options.num_words) + " words per half");
  }
  InvertedMultiIndex index;
  index.projection_ = std::move(projection);
  index.half_dimension_[0] = dim / 2;
  index.half_dimension_[1] = dim - dim / 2;

  std::vector<float> projected;
  index.projection_.ProjectAll(database.descriptors, &projected);

  const size_t n_train = std::min(n, static_cast<size_t>(options.max_training_points));
  for (int half = 0; half < 2; ++half) {
    const int hd = index.half_dimension_[half];
    const int offset = half == 0 ? 0 : index.half_dimension_[0];
    std::vector<float> sample(n_train * hd);
    for (size_t s = 0; s < n_train; ++s) {
      const float* src = projected.data() + (s * n / n_train) * dim + offset;
      std::copy_n(src, hd, sample.data() + s * hd);
    }
    KMeansOptions kmeans;
    kmeans.num_clusters = options.num_words;
    kmeans.max_iterations = options.kmeans_iterations;
    kmeans.seed = options.seed + static_cast<uint64_t>(half);
    LONGMAP_ASSIGN_OR_RETURN(index.codebooks_[half], TrainKMeans(sample, hd, kmeans));
  }

  // Counting sort into cells: one pass to size them, one to place.
  const size_t num_cells = static_cast<size_t>(options.num_words) * options.num_words;
  std::vector<uint32_t> cell_of(n);
  std::vector<uint32_t> offsets(num_cells + 1, 0);
  for (size_t i = 0; i < n; ++i) {
    cell_of[i] = index.CellOf(projected.data() + i * dim);
    ++offsets[cell_of[i] + 1];
  }
  for (size_t c = 0; c < num_cells; ++c) offsets[c + 1] += offsets[c];
  std::vector<uint32_t> cursor(offsets.begin(), offsets.end() - 1);
  std::vector<Descriptor> descriptors(n);
  std::vector<uint32_t> observation(n), landmark(n), keyframe(n);
  std::vector<float> cell_projected(n * dim);
  for (size_t i = 0; i < n; ++i) {
    const uint32_t slot = cursor[cell_of[i]]++;
    descriptors[slot] = database.descriptors[i];
    observation[slot] = static_cast<uint32_t>(i);
    landmark[slot] = database.landmark_of[i];
    keyframe[slot] = database.keyframe_of[i];
    std::copy_n(projected.data() + i * dim, dim, cell_projected.data() + static_cast<size_t>(slot) * dim);
  }
  index.cell_offsets_ = PodArray<uint32_t>(std::move(offsets));
  index.descriptors_ = PodArray<Descriptor>(std::move(descriptors));
  index.observation_ = PodArray<uint32_t>(std::move(observation));
  index.landmark_ = PodArray<uint32_t>(std::move(landmark));
  index.keyframe_ = PodArray<uint32_t>(std::move(keyframe));
  index.projected_ = PodArray<float>(std::move(cell_projected));
  index.BuildDerived();
  return index;
}

uint32_t InvertedMultiIndex::CellOf(const float* projected) const {
  const int w1 = codebooks_[0].Nearest(projected);
  const int w2 = codebooks_[1].Nearest(projected + half_dimension_[0]);
  return static_cast<uint32_t>(w1) * static_cast<uint32_t>(num_words()) + static_cast<uint32_t>(w2);
}

void InvertedMultiIndex::CollectCandidates(const float* projected,
                                           const MultiIndexQueryOptions& options, MultiIndexScratch* s,
                                           std::vector<uint32_t>* ranges) const {
  const int k_words = num_words();
  const int l = std::min(options.words_per_half, k_words);
  for (int half = 0; half < 2; ++half) {
    s->word_distances[half].resize(static_cast<size_t>(l));
    s->word_order[half].resize(static_cast<size_t>(l));
    codebooks_[half].NearestWords(projected + (half == 0 ? 0 : half_dimension_[0]), l, s->word_order[half].data(),
                                  s->word_distances[half].data());
  }
  const auto& d1 = s->word_distances[0];  // by rank
  const auto& d2 = s->word_distances[1];
  const auto& o1 = s->word_order[0];
  const auto& o2 = s->word_order[1];
  // The non-empty cells among the l x l pairs of nearest words, visited cheapest first: exactly
  // the multi-sequence order (increasing d1(i) + d2(j), ties by rank, as the packed keys sort).
  // Costing all l^2 pairs beats the priority queue: l^2 = 64 adds and bit tests (the K^2-bit
  // occupancy map, 125 kB for K = 1000, is cache-resident) against a heap pop and up to two
  // pushes per visited cell, and most visited cells are empty. The offsets of the non-empty
  // cells are prefetched as they are found, so their cache misses overlap; a min-heap then
  // yields cells in order only until the budget is met (typically a fraction of them), instead
  // of sorting all.
  auto& keys = s->heap;
  keys.clear();
  for (int i = 0; i < l; ++i) {
    const uint32_t row = static_cast<uint32_t>(o1[i]) * static_cast<uint32_t>(k_words);
    const float cost_i = d1[i];
    for (int j = 0; j < l; ++j) {
      const uint32_t cell = row + static_cast<uint32_t>(o2[j]);
      if ((occupied_[cell >> 6] >> (cell & 63)) & 1u) {
        keys.push_back(PackCell(cost_i + d2[j], i, j));
        __builtin_prefetch(&cell_offsets_[cell]);
      }
    }
  }
  std::make_heap(keys.begin(), keys.end(), std::greater<>());
  ranges->clear();  // flattened [begin, end) ranges of entries
  size_t num_candidates = 0;
  for (int visited = 0; !keys.empty() && visited < options.max_cells &&
                        num_candidates < static_cast<size_t>(options.max_candidates);
       ++visited) {
    std::pop_heap(keys.begin(), keys.end(), std::greater<>());
    const int i = static_cast<int>((keys.back() >> 16) & 0xFFFF);
    const int j = static_cast<int>(keys.back() & 0xFFFF);
    keys.pop_back();
    const uint32_t cell = static_cast<uint32_t>(o1[i]) * static_cast<uint32_t>(k_words) + static_cast<uint32_t>(o2[j]);
    const uint32_t begin = cell_offsets_[cell];
    const uint32_t end = cell_offsets_[cell + 1];
    ranges->push_back(begin);
    ranges->push_back(end);
    num_candidates += end - begin;
  }
  for (size_t r = 0; r < ranges->size(); r += 2) {
    for (uint32_t e = (*ranges)[r]; e < (*ranges)[r + 1]; ++e) __builtin_prefetch(&descriptors_[e]);
  }
}

void InvertedMultiIndex::BuildDerived() {
  landmark_bound_ = 0;
  for (uint32_t l : landmark_) landmark_bound_ = std::max<uint64_t>(landmark_bound_, uint64_t{l} + 1);
  const size_t num_cells = cell_offsets_.size() - 1;
  occupied_.assign((num_cells + 63) / 64, 0);
  for (size_t c = 0; c < num_cells; ++c) {
    if (cell_offsets_[c + 1] > cell_offsets_[c]) occupied_[c >> 6] |= 1ull << (c & 63);
  }
}

void InvertedMultiIndex::Candidates(const Descriptor& query, const MultiIndexQueryOptions& options,
                                    MultiIndexScratch* scratch,
                                    std::vector<uint32_t>* observations) const {
  scratch->projected.resize(static_cast<size_t>(projection_.dimension()));
  projection_.Project(query, scratch->projected.data());
  const std::vector<uint32_t>& ranges = scratch->candidates[0];
  CollectCandidates(scratch->projected.data(), options, scratch, &scratch->candidates[0]);
  observations->clear();
  for (size_t r = 0; r < ranges.size(); r += 2) {
    for (uint32_t e = ranges[r]; e < ranges[r + 1]; ++e) {
      observations->push_back(observation_[e]);
    }
  }
}

void InvertedMultiIndex::Query(std::span<const Descriptor> queries,
                               const MultiIndexQueryOptions& options, MultiIndexScratch* s,
                               std::vector<IndexMatch>* matches) const {
  LONGMAP_CHECK(options.Validate().ok(), options.Validate().ToString());
  if (size() == 0) return;
  const int dim = projection_.dimension();
  const size_t k = static_cast<size_t>(options.num_neighbors > 0 ? options.num_neighbors
                                                                 : AutoNumNeighbors(size()));
  // All projections first: batched, they read the projection table once per query frame.
  s->projected.resize(queries.size() * static_cast<size_t>(dim));
  projection_.ProjectMany(queries, s->projected.data());
  auto projected = [&](size_t q) { return s->projected.data() + q * static_cast<size_t>(dim); };
  // Software-pipelined by one keypoint: the candidates of q + 1 are collected (and their
  // descriptors prefetched) before q is ranked, so the ~400 scattered cache lines a keypoint
  // reads arrive while the previous one is being ranked instead of stalling its own ranking.
  if (!queries.empty()) CollectCandidates(projected(0), options, s, &s->candidates[0]);
  for (size_t q = 0; q < queries.size(); ++q) {
    if (q + 1 < queries.size()) CollectCandidates(projected(q + 1), options, s, &s->candidates[(q + 1) & 1]);
    const float* x = projected(q);
    const std::vector<uint32_t>& ranges = s->candidates[q & 1];
    s->ranked.clear();
    for (size_t r = 0; r < ranges.size(); r += 2) {
      const uint32_t begin = ranges[r];
      const uint32_t count = ranges[r + 1] - begin;
      if (options.ranking == CandidateRanking::kHamming) {
        s->hamming.resize(count);
        HammingDistances(queries[q], std::span(descriptors_.data() + begin, count), s->hamming);
        for (uint32_t c = 0; c < count; ++c) {
          if (s->hamming[c] <= options.max_hamming_distance) {
            s->ranked.emplace_back(static_cast<float>(s->hamming[c]), begin + c);
          }
        }
      } else {
        for (uint32_t c = 0; c < count; ++c) {
          const float* p = projected_.data() + static_cast<size_t>(begin + c) * dim;
          float d = 0.0f;
          for (int r2 = 0; r2 < dim; ++r2) d += (p[r2] - x[r2]) * (p[r2] - x[r2]);
          s->ranked.emplace_back(std::sqrt(d), begin + c);
        }
      }
    }
    const size_t keep = std::min(k, s->ranked.size());
    std::partial_sort(s->ranked.begin(), s->ranked.begin() + keep, s->ranked.end());
    for (size_t r = 0; r < keep; ++r) {
      const uint32_t e = s->ranked[r].second;
      if (options.ranking == CandidateRanking::kProjectedL2 &&
          options.max_hamming_distance < kDescriptorBits &&
          HammingDistance(queries[q], descriptors_[e]) > options.max_hamming_distance) {
        continue;
      }
      matches->push_back({static_cast<uint32_t>(q), observation_[e], landmark_[e], keyframe_[e],
                          s->ranked[r].first});
    }
  }
}

size_t InvertedMultiIndex::MemoryBytes() const {
  return cell_offsets_.size() * sizeof(uint32_t) + occupied_.size() * sizeof(uint64_t) +
         descriptors_.size() * sizeof(Descriptor) +
         (observation_.size() + landmark_.size() + keyframe_.size()) * sizeof(uint32_t) +
         projected_.size() * sizeof(float) +
         (codebooks_[0].centers_soa().size() + codebooks_[1].centers_soa().size()) * sizeof(float);
}

double InvertedMultiIndex::OccupiedCellFraction() const {
  if (cell_offsets_.size() < 2) return 0.0;
  size_t occupied = 0;
  for (size_t c = 0; c + 1 < cell_offsets_.size(); ++c) occupied += cell_offsets_[c + 1] > cell_offsets_[c];
  return static_cast<double>(occupied) / static_cast<double>(cell_offsets_.size() - 1);
}

uint32_t InvertedMultiIndex::LargestCell() const {
  uint32_t largest = 0;
  for (size_t c = 0; c + 1 < cell_offsets_.size(); ++c) {
    largest = std::max(largest, cell_offsets_[c + 1] - cell_offsets_[c]);
  }
  return largest;
}

core::Status InvertedMultiIndex::WriteChunks(core::ContainerWriter* w) const {
  const auto& matrix = projection_.matrix();
  LONGMAP_RETURN_IF_ERROR(
      w->WriteArray("projection", std::span<const float>(matrix.data(), static_cast<size_t>(matrix.size()))));
  LONGMAP_RETURN_IF_ERROR(w->WriteArray("codebook_1", codebooks_[0].centers_soa()));
  LONGMAP_RETURN_IF_ERROR(w->WriteArray("codebook_2", codebooks_[1].centers_soa()));
  LONGMAP_RETURN_IF_ERROR(w->WriteArray("cell_offsets", cell_offsets_.span()));
  LONGMAP_RETURN_IF_ERROR(w->WriteArray("descriptors", descriptors_.span()));
  LONGMAP_RETURN_IF_ERROR(w->WriteArray("observations", observation_.span()));
  LONGMAP_RETURN_IF_ERROR(w->WriteArray("landmarks", landmark_.span()));
  LONGMAP_RETURN_IF_ERROR(w->WriteArray("keyframes", keyframe_.span()));
  return w->WriteArray("projected", projected_.span());
}

core::Expected<InvertedMultiIndex> InvertedMultiIndex::ReadChunks(const core::ContainerReader& r,
                                                                  const Shape& shape) {
  auto corrupt = [&](const std::string& message) { return core::Corrupt(r.path() + ": " + message); };
  // Counts bound before any size is computed from them, so no product overflows.
  if (shape.projection_rows < 2 || shape.projection_rows > kDescriptorBits) {
    return corrupt("projection_rows " + std::to_string(shape.projection_rows) + ", expected 2..512");
  }
  if (shape.num_words < 1 || shape.num_words > kMaxWords) {
    return corrupt("num_words " + std::to_string(shape.num_words) + ", expected 1..4096");
  }
  constexpr uint64_t kMaxCount = 0xFFFFFFFFull;
  if (shape.num_entries > kMaxCount || shape.num_landmarks > kMaxCount || shape.num_keyframes > kMaxCount) {
    return corrupt("counts beyond 2^32 (entries " + std::to_string(shape.num_entries) + ", landmarks " +
                   std::to_string(shape.num_landmarks) + ", keyframes " + std::to_string(shape.num_keyframes) + ")");
  }
  const uint64_t rows = static_cast<uint64_t>(shape.projection_rows);
  const uint64_t words = static_cast<uint64_t>(shape.num_words);
  const uint64_t n = shape.num_entries;
  LONGMAP_ASSIGN_OR_RETURN(const std::span<const float> projection,
                           r.Array<float>("projection", rows * kDescriptorBits));
  DescriptorProjection::Matrix matrix(shape.projection_rows, kDescriptorBits);
  std::copy(projection.begin(), projection.end(), matrix.data());
  if (!matrix.allFinite()) return corrupt("chunk 'projection': non-finite values");
  MultiIndexArrays a;
  LONGMAP_ASSIGN_OR_RETURN(a.codebook_soa[0], r.Array<float>("codebook_1", (rows / 2) * words));
  LONGMAP_ASSIGN_OR_RETURN(a.codebook_soa[1], r.Array<float>("codebook_2", (rows - rows / 2) * words));
  LONGMAP_ASSIGN_OR_RETURN(a.cell_offsets, r.Array<uint32_t>("cell_offsets", words * words + 1));
  LONGMAP_ASSIGN_OR_RETURN(a.descriptors, r.Array<Descriptor>("descriptors", n));
  LONGMAP_ASSIGN_OR_RETURN(a.observations, r.Array<uint32_t>("observations", n));
  LONGMAP_ASSIGN_OR_RETURN(a.landmarks, r.Array<uint32_t>("landmarks", n));
  LONGMAP_ASSIGN_OR_RETURN(a.keyframes, r.Array<uint32_t>("keyframes", n));
  LONGMAP_ASSIGN_OR_RETURN(a.projected, r.Array<float>("projected", n * rows));
  core::Expected<InvertedMultiIndex> index =
      FromArrays(DescriptorProjection(std::move(matrix)), shape.num_words, a, shape.num_landmarks,
                 shape.num_keyframes, r.file());
  if (!index.ok()) {
    // FromArrays names the array first ("landmarks: entry 5: ..."), which is the chunk's name.
    const std::string& m = index.status().message();
    const size_t colon = m.find(": ");
    return corrupt(colon == std::string::npos ? m : "chunk '" + m.substr(0, colon) + "'" + m.substr(colon));
  }
  return index;
}

core::Status InvertedMultiIndex::Save(const std::string& path) const {
  LONGMAP_ASSIGN_OR_RETURN(core::ContainerWriter w, core::ContainerWriter::Open(path, kFormat));
  uint64_t keyframe_bound = 0;
  for (uint32_t k : keyframe_) keyframe_bound = std::max<uint64_t>(keyframe_bound, uint64_t{k} + 1);
  const Shape s{projection_.dimension(), num_words(), size(), landmark_bound_, keyframe_bound};
  core::PayloadWriter header;
  header.Put<int32_t>(s.projection_rows);
  header.Put<int32_t>(s.num_words);
  header.Put<uint64_t>(s.num_entries);
  header.Put<uint64_t>(s.num_landmarks);
  header.Put<uint64_t>(s.num_keyframes);
  LONGMAP_RETURN_IF_ERROR(w.WriteChunk("index", header.bytes()));
  LONGMAP_RETURN_IF_ERROR(WriteChunks(&w));
  return w.Commit();
}

core::Expected<InvertedMultiIndex> InvertedMultiIndex::Load(const std::string& path) {
  LONGMAP_ASSIGN_OR_RETURN(const core::ContainerReader r, core::ContainerReader::Open(path, kFormat));
  LONGMAP_RETURN_IF_ERROR(r.VerifyAll());
  LONGMAP_ASSIGN_OR_RETURN(const size_t header_chunk, r.Find("index"));
  LONGMAP_ASSIGN_OR_RETURN(core::PayloadReader header, r.Fields(header_chunk));
  Shape s;
  LONGMAP_RETURN_IF_ERROR(header.Get(&s.projection_rows, "projection_rows"));
  LONGMAP_RETURN_IF_ERROR(header.Get(&s.num_words, "num_words"));
  LONGMAP_RETURN_IF_ERROR(header.Get(&s.num_entries, "num_entries"));
  LONGMAP_RETURN_IF_ERROR(header.Get(&s.num_landmarks, "num_landmarks"));
  LONGMAP_RETURN_IF_ERROR(header.Get(&s.num_keyframes, "num_keyframes"));
  LONGMAP_RETURN_IF_ERROR(header.Finish());
  return ReadChunks(r, s);
}

MultiIndexArrays InvertedMultiIndex::arrays() const {
  MultiIndexArrays a;
  a.codebook_soa[0] = codebooks_[0].centers_soa();
  a.codebook_soa[1] = codebooks_[1].centers_soa();
  a.cell_offsets = cell_offsets_.span();
  a.descriptors = descriptors_.span();
  a.observations = observation_.span();
  a.landmarks = landmark_.span();
  a.keyframes = keyframe_.span();
  a.projected = projected_.span();
  return a;
}

core::Expected<InvertedMultiIndex> InvertedMultiIndex::FromArrays(
    DescriptorProjection projection, int num_words, const MultiIndexArrays& a,
    uint64_t num_landmarks, uint64_t num_keyframes, std::shared_ptr<const void> keeper) {
  const int dim = projection.dimension();
  if (dim < 2) return core::InvalidArgument("projection: expected >= 2 rows, got " + std::to_string(dim));
  if (num_words < 1 || num_words > kMaxWords) {
    return core::InvalidArgument("num_words: expected 1..4096, got " + std::to_string(num_words));
  }
  InvertedMultiIndex index;
  index.half_dimension_[0] = dim / 2;
  index.half_dimension_[1] = dim - dim / 2;
  auto size_error = [](const char* name, uint64_t expected, uint64_t got) {
    return core::InvalidArgument(std::string(name) + ": expected " + std::to_string(expected) +
                                 " elements, got " + std::to_string(got));
  };
  for (int half = 0; half < 2; ++half) {
    const char* name = half == 0 ? "codebook_1" : "codebook_2";
    const uint64_t expected = static_cast<uint64_t>(index.half_dimension_[half]) * num_words;
    if (a.codebook_soa[half].size() != expected) return size_error(name, expected, a.codebook_soa[half].size());
    if (!AllFinite(a.codebook_soa[half])) return core::InvalidArgument(std::string(name) + ": non-finite values");
    index.codebooks_[half] = Codebook(index.half_dimension_[half], num_words,
                                      std::vector<float>(a.codebook_soa[half].begin(), a.codebook_soa[half].end()));
  }
  const uint64_t num_cells = static_cast<uint64_t>(num_words) * num_words;
  const uint64_t n = a.descriptors.size();
  if (n > 0xFFFFFFFFull) return core::InvalidArgument("descriptors: more than 2^32 entries");
  if (a.cell_offsets.size() != num_cells + 1) return size_error("cell_offsets", num_cells + 1, a.cell_offsets.size());
  if (a.observations.size() != n) return size_error("observations", n, a.observations.size());
  if (a.landmarks.size() != n) return size_error("landmarks", n, a.landmarks.size());
  if (a.keyframes.size() != n) return size_error("keyframes", n, a.keyframes.size());
  if (a.projected.size() != n * dim) return size_error("projected", n * dim, a.projected.size());
  if (const core::Status valid = CheckCellOffsets(a.cell_offsets, n); !valid.ok()) {
    return core::InvalidArgument("cell_offsets: " + valid.message());
  }
  // Each observation exactly once: the entries are a permutation of the database.
  std::vector<uint64_t> seen((n + 63) / 64, 0);
  for (size_t e = 0; e < n; ++e) {
    const uint32_t o = a.observations[e];
    if (o >= n || ((seen[o >> 6] >> (o & 63)) & 1u)) {
      return core::InvalidArgument("observations: entry " + std::to_string(e) + " names observation " +
                                   std::to_string(o) + (o >= n ? ", out of range" : " a second time"));
    }
    seen[o >> 6] |= 1ull << (o & 63);
  }
  for (size_t e = 0; e < n; ++e) {
    if (a.landmarks[e] >= num_landmarks) {
      return core::InvalidArgument("landmarks: entry " + std::to_string(e) + ": landmark " +
                                   std::to_string(a.landmarks[e]) + " >= " + std::to_string(num_landmarks) +
                                   " landmarks");
    }
    if (a.keyframes[e] >= num_keyframes) {
      return core::InvalidArgument("keyframes: entry " + std::to_string(e) + ": keyframe " +
                                   std::to_string(a.keyframes[e]) + " >= " + std::to_string(num_keyframes) +
                                   " keyframes");
    }
  }
  if (!AllFinite(a.projected)) return core::InvalidArgument("projected: non-finite values");
  index.projection_ = std::move(projection);
  index.cell_offsets_ = PodArray<uint32_t>(a.cell_offsets, keeper);
  index.descriptors_ = PodArray<Descriptor>(a.descriptors, keeper);
  index.observation_ = PodArray<uint32_t>(a.observations, keeper);
  index.landmark_ = PodArray<uint32_t>(a.landmarks, keeper);
  index.keyframe_ = PodArray<uint32_t>(a.keyframes, keeper);
  index.projected_ = PodArray<float>(a.projected, std::move(keeper));
  index.BuildDerived();
  return index;
}

}  // namespace longmap::loc
