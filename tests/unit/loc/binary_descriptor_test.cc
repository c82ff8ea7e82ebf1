#include "shared/loc/binary_descriptor.h"

#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace longmap::loc {
namespace {

Descriptor RandomDescriptor(std::mt19937_64* rng) {
  Descriptor d;
  for (auto& b : d.bytes) b = static_cast<uint8_t>((*rng)() & 0xFF);
  return d;
}

int NaiveHamming(const Descriptor& a, const Descriptor& b) {
  int d = 0;
  for (int i = 0; i < kDescriptorBits; ++i) d += a.Bit(i) != b.Bit(i);
  return d;
}

TEST(BinaryDescriptorTest, BitOrderFollowsOpenCv) {
  Descriptor d;
  d.bytes[0] = 0b00000101;
  d.bytes[63] = 0b10000000;
  EXPECT_TRUE(d.Bit(0));
  EXPECT_FALSE(d.Bit(1));
  EXPECT_TRUE(d.Bit(2));
  EXPECT_TRUE(d.Bit(511));
  const DescriptorBits bits = UnpackBits(d);
  EXPECT_EQ(bits.sum(), 3.0f);
  EXPECT_EQ(bits[2], 1.0f);
  EXPECT_EQ(bits[511], 1.0f);
  d.SetBit(2, false);
  d.SetBit(9, true);
  EXPECT_EQ(d.bytes[0], 0b00000001);
  EXPECT_EQ(d.bytes[1], 0b00000010);
}

TEST(BinaryDescriptorTest, HammingMatchesBitByBitCount) {
  std::mt19937_64 rng(1);
  const Descriptor query = RandomDescriptor(&rng);
  std::vector<Descriptor> candidates;
  for (int i = 0; i < 100; ++i) candidates.push_back(RandomDescriptor(&rng));
  candidates.push_back(query);
  Descriptor inverted = query;
  for (auto& b : inverted.bytes) b = static_cast<uint8_t>(~b);
  candidates.push_back(inverted);
  std::vector<uint16_t> distances(candidates.size());
  HammingDistances(query, candidates, distances);
  for (size_t i = 0; i < candidates.size(); ++i) {
    EXPECT_EQ(distances[i], NaiveHamming(query, candidates[i])) << i;
    EXPECT_EQ(HammingDistance(query, candidates[i]), distances[i]);
  }
  EXPECT_EQ(distances[100], 0);
  EXPECT_EQ(distances[101], 512);
}

TEST(BinaryDescriptorTest, CooccurrenceCountsPairsOfSetBits) {
  std::mt19937_64 rng(2);
  std::vector<Descriptor> descriptors;
  // More than one 16384-descriptor chunk, to cover the chunk boundary.
  for (int i = 0; i < 17000; ++i) descriptors.push_back(RandomDescriptor(&rng));
  std::vector<int64_t> indices;
  for (int i = 0; i < 17000; i += 2) indices.push_back(i);
  Eigen::MatrixXd counts = Eigen::MatrixXd::Zero(512, 512);
  Eigen::VectorXd ones = Eigen::VectorXd::Zero(512);
  AccumulateBitCooccurrence(descriptors, indices, &counts, &ones);
  for (const auto& [a, b] : std::vector<std::pair<int, int>>{{0, 0}, {0, 1}, {7, 300}, {511, 3}, {200, 200}}) {
    int expected = 0;
    for (int64_t i : indices) expected += descriptors[i].Bit(a) && descriptors[i].Bit(b);
    EXPECT_EQ(counts(a, b), expected) << a << "," << b;
    EXPECT_EQ(counts(b, a), expected);
  }
  int expected_ones = 0;
  for (int64_t i : indices) expected_ones += descriptors[i].Bit(77);
  EXPECT_EQ(ones(77), expected_ones);
}

}  // namespace
}  // namespace longmap::loc
