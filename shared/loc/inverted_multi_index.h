#pragma once

// Inverted multi-index (Babenko & Lempitsky, CVPR 2012) over projected descriptors. The projected
// vector (descriptor_projection.h, 10-D by default) is split into two halves; each half has its own
// k-means vocabulary of K words (maplab: K = 1000), so the index has K^2 cells and a database
// descriptor lives in the cell of its nearest (word1, word2). Cells are stored contiguously (CSR:
// cell_offsets[c] .. cell_offsets[c + 1]) with everything a query touches, so a visited cell is
// one sequential read.
//
// A query ranks the words of each half by distance, then visits cells in increasing
// d1(i) + d2(j), the multi-sequence order, until enough candidates or non-empty cells are
// collected. With the few nearest words per half used here (8), costing all 8 x 8 pairs and
// selecting the cheapest non-empty ones gives the same order as the multi-sequence priority
// queue at a fraction of its cost. An occupancy bitmap skips empty cells without touching memory, and the offsets and entries of the chosen cells are
// prefetched together, so a query pays roughly one memory latency instead of one per cell. Candidates are then
// ranked and the k best kept:
//  - kHamming (default): by Hamming distance on the raw 512 bits. The 10-D projection keeps only
//    the most discriminative directions and is a good candidate generator but a lossy distance;
//    the exact Hamming distance separates the true observation from look-alikes among a few
//    hundred candidates much better (tests/unit/loc measures both), and costs 8 POPCNTs.
//  - kProjectedL2: by L2 in the projected space, as maplab does.

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "shared/core/binary_container.h"
#include "shared/core/status.h"
#include "shared/loc/descriptor_projection.h"
#include "shared/loc/kmeans.h"
#include "shared/loc/localization_database.h"
#include "shared/loc/pod_array.h"

namespace longmap::loc {

struct MultiIndexBuildOptions {
  int num_words = 1000;              // words per half (maplab: 1000), at most 4096
  int max_training_points = 100000;  // k-means sample, evenly spread over the database
  int kmeans_iterations = 30;        // Lloyd iterations at most
  uint64_t seed = 1;                 // k-means++ seed
  core::Status Validate() const;
};

enum class CandidateRanking { kHamming, kProjectedL2 };
const char* CandidateRankingName(CandidateRanking ranking);  // "hamming", "projected_l2"
core::Expected<CandidateRanking> CandidateRankingFromName(const std::string& name);

struct MultiIndexQueryOptions {
  int num_neighbors = -1;        // k; -1 = AutoNumNeighbors(database size), as maplab
  int words_per_half = 8;        // nearest words per half fed to the multi-sequence search.
                                 // Paper scale (bench-loc): 8 localizes every query as 16 does
                                 // (landmark recall 0.52 vs 0.60) at p50 9.6 vs 13.9 ms CPU
  int max_cells = 64;            // stop after this many non-empty cells (maplab: 10 cells)
  int max_candidates = 400;      // ... or once this many candidates are collected
  CandidateRanking ranking = CandidateRanking::kHamming;
  int max_hamming_distance = 512;  // drop neighbours farther than this (bits; 512 = keep all)
  core::Status Validate() const;
};

// One retrieved neighbour of one query descriptor.
struct IndexMatch {
  uint32_t query = 0;         // index of the query descriptor
  uint32_t observation = 0;   // index into the database the index was built from
  uint32_t landmark = 0;
  uint32_t keyframe = 0;
  float distance = 0.0f;      // Hamming bits or projected L2, per the ranking
};

// Reusable buffers so that a query allocates nothing after the first.
struct MultiIndexScratch {
  std::vector<float> word_distances[2];  // squared distance of the nearest words, by rank
  std::vector<int> word_order[2];        // the nearest words per half, nearest first
  std::vector<uint64_t> heap;           // packed (cost, i, j) of non-empty cells, see the .cc
  std::vector<uint32_t> candidates[2];  // [begin, end) entry ranges; two: Query pipelines keypoints
  std::vector<uint16_t> hamming;
  std::vector<std::pair<float, uint32_t>> ranked;
  std::vector<float> projected;
};

// The stored arrays of an index, as InvertedMultiIndex::arrays() exposes them and FromArrays()
// takes them (a localization map file holds them as chunks). Entries are in cell order.
struct MultiIndexArrays {
  std::span<const float> codebook_soa[2];   // half_dimension[h] x num_words, dimension-major
  std::span<const uint32_t> cell_offsets;   // num_words^2 + 1
  std::span<const Descriptor> descriptors;  // per entry
  std::span<const uint32_t> observations;   // per entry: index in the database built from
  std::span<const uint32_t> landmarks;      // per entry
  std::span<const uint32_t> keyframes;      // per entry
  std::span<const float> projected;         // entries x projection dimension
};

class InvertedMultiIndex {
 public:
  InvertedMultiIndex() = default;

  // Trains the two vocabularies on a sample of the database's projected descriptors and inserts
  // every observation.
  static core::Expected<InvertedMultiIndex> Build(DescriptorProjection projection,
                                                  const LocalizationDatabase& database,
                                                  const MultiIndexBuildOptions& options);

  // The k nearest database observations of each query descriptor, appended to *matches in query
  // order (at most k per query).
  void Query(std::span<const Descriptor> queries, const MultiIndexQueryOptions& options,
             MultiIndexScratch* scratch, std::vector<IndexMatch>* matches) const;
  // Candidates a single query would rank, for tests and tuning (entry observation indices).
  void Candidates(const Descriptor& query, const MultiIndexQueryOptions& options,
                  MultiIndexScratch* scratch, std::vector<uint32_t>* observations) const;

  size_t size() const { return landmark_.size(); }
  // Landmark indices in the index are < landmark_bound(): the landmark table must be that long.
  uint64_t landmark_bound() const { return landmark_bound_; }
  int num_words() const { return codebooks_[0].num_words(); }
  const DescriptorProjection& projection() const { return projection_; }
  // Bytes held by the index arrays.
  size_t MemoryBytes() const;
  // Fraction of non-empty cells and the largest cell, for tuning.
  double OccupiedCellFraction() const;
  uint32_t LargestCell() const;

  // Views of the stored arrays, valid while the index lives.
  MultiIndexArrays arrays() const;
  // An index over arrays stored elsewhere (a memory-mapped file kept alive by `keeper`); the
  // spans are used in place, not copied. Checks every size against num_words and the projection,
  // that offsets start at 0, never decrease and end at the entry count, that observations are
  // < entries, landmarks < num_landmarks, keyframes < num_keyframes and floats finite; errors
  // name the array ("cell_offsets: decreasing at cell 17").
  static core::Expected<InvertedMultiIndex> FromArrays(DescriptorProjection projection, int num_words,
                                                       const MultiIndexArrays& arrays,
                                                       uint64_t num_landmarks, uint64_t num_keyframes,
                                                       std::shared_ptr<const void> keeper);

  // The sizes a file states before its arrays, bounded by ReadChunks before any size is computed
  // from them.
  struct Shape {
    int projection_rows = 0;
    int num_words = 0;
    uint64_t num_entries = 0;
    uint64_t num_landmarks = 0;  // bounds the entries' landmark indices
    uint64_t num_keyframes = 0;  // bounds the entries' keyframe indices
  };
  // The index as chunks of a core binary container, the same in its own file and in a
  // localization map: 'projection' (rows x 512 float32), 'codebook_1', 'codebook_2' (SoA
  // float32), 'cell_offsets' (K^2 + 1 uint32), then per entry in cell order 'descriptors' (64 B),
  // 'observations', 'landmarks', 'keyframes' (uint32), 'projected' (float32 x rows).
  core::Status WriteChunks(core::ContainerWriter* writer) const;
  // The index over those chunks of `reader`, used in place (the arrays view the mapping): every
  // size against `shape`, then FromArrays' checks; errors name the file and the chunk
  // ("map.loc: chunk 'landmarks': entry 5: landmark 9 >= 9 landmarks").
  static core::Expected<InvertedMultiIndex> ReadChunks(const core::ContainerReader& reader, const Shape& shape);

  // File format (a core binary container, magic "LMIMI", version 2): chunk 'index' (int32
  // projection rows, int32 words K, uint64 entries, landmarks, keyframes), then WriteChunks'. Load
  // maps the file and uses the arrays in place, after ReadChunks' checks and every checksum.
  core::Status Save(const std::string& path) const;
  static core::Expected<InvertedMultiIndex> Load(const std::string& path);

 private:
  // The entry ranges of the cells to visit, into *ranges; their descriptors are prefetched.
  void CollectCandidates(const float* projected, const MultiIndexQueryOptions& options,
                         MultiIndexScratch* scratch, std::vector<uint32_t>* ranges) const;
  uint32_t CellOf(const float* projected) const;
  void BuildDerived();  // occupancy bitmap and landmark bound, from the stored arrays

  DescriptorProjection projection_;
  Codebook codebooks_[2];
  int half_dimension_[2] = {0, 0};
  PodArray<uint32_t> cell_offsets_;      // K^2 + 1
  std::vector<uint64_t> occupied_;       // K^2 bits: cell non-empty (derived, not stored)
  uint64_t landmark_bound_ = 0;          // 1 + the largest landmark index (derived)
  PodArray<Descriptor> descriptors_;     // entries in cell order
  PodArray<uint32_t> observation_;
  PodArray<uint32_t> landmark_;
  PodArray<uint32_t> keyframe_;
  PodArray<float> projected_;            // entries x dimension
};

}  // namespace longmap::loc
