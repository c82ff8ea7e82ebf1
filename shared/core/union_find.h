#pragma once

// Disjoint sets over the dense indices 0..n-1 (Tarjan 1975): union by size keeps every tree
// O(log n) deep and path halving flattens it as Find walks, so a sequence of m operations costs
// O(m alpha(n)).
//
// Find returns the tree's root, which depends on the order of the unions. Callers that need a
// label that does not (a deterministic tie-break, a gauge chosen as "the component's first
// vertex") use Smallest: the smallest index in the set, kept per root at no extra cost.

#include <algorithm>
#include <cstddef>
#include <numeric>
#include <utility>
#include <vector>

#include "shared/core/check.h"

namespace longmap::core {

class UnionFind {
 public:
  explicit UnionFind(size_t n) : parent_(n), size_(n, 1), smallest_(n) {
    std::iota(parent_.begin(), parent_.end(), size_t{0});
    std::iota(smallest_.begin(), smallest_.end(), size_t{0});
  }

  size_t size() const { return parent_.size(); }

  size_t Find(size_t x) {
    LONGMAP_CHECK(x < parent_.size(), "union-find: index out of range");
    while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];  // path halving
    return x;
  }

  // Joins the sets of a and b; false if they were one set already.
  bool Union(size_t a, size_t b) {
    a = Find(a);
    b = Find(b);
    if (a == b) return false;
    if (size_[a] < size_[b]) std::swap(a, b);
    parent_[b] = a;
    size_[a] += size_[b];
    smallest_[a] = std::min(smallest_[a], smallest_[b]);
    return true;
  }

  bool Same(size_t a, size_t b) { return Find(a) == Find(b); }
  // Number of elements in x's set.
  size_t SetSize(size_t x) { return size_[Find(x)]; }
  // The smallest index in x's set: the same label whatever the order of the unions.
  size_t Smallest(size_t x) { return smallest_[Find(x)]; }

 private:
  std::vector<size_t> parent_;
  std::vector<size_t> size_;      // valid at roots
  std::vector<size_t> smallest_;  // valid at roots
};

}  // namespace longmap::core
