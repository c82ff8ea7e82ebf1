#include "shared/sim/synthetic_descriptors.h"

#include <algorithm>
#include <cmath>

#include "shared/core/check.h"

namespace longmap::sim {
namespace {

constexpr int kPatternPoints = 60;

uint64_t SplitMix64(uint64_t* x) {
  uint64_t z = (*x += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// Inverse standard normal CDF at the 2^16 bin centres, by bisection on erfc (built once).
const std::vector<float>& InverseNormalTable() {
  static const std::vector<float> table = [] {
    std::vector<float> t(1 << 16);
    for (size_t i = 0; i < t.size(); ++i) {
      const double p = (static_cast<double>(i) + 0.5) / static_cast<double>(t.size());
      double lo = -8.0;
      double hi = 8.0;
      for (int it = 0; it < 50; ++it) {
        const double mid = 0.5 * (lo + hi);
        (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p ? lo : hi) = mid;
      }
      t[i] = static_cast<float>(0.5 * (lo + hi));
    }
    return t;
  }();
  return table;
}

// BRISK's sampling pattern: rings of 1, 10, 14, 15, 20 points at radii 0, 2.9, 4.9, 7.4, 10.8 px.
std::vector<Eigen::Vector2d> BriskPattern() {
  const int counts[5] = {1, 10, 14, 15, 20};
  const double radii[5] = {0.0, 2.9, 4.9, 7.4, 10.8};
  std::vector<Eigen::Vector2d> points;
  for (int ring = 0; ring < 5; ++ring) {
    for (int i = 0; i < counts[ring]; ++i) {
      const double angle = 2.0 * M_PI * i / counts[ring] + (ring % 2 ? M_PI / counts[ring] : 0.0);
      points.emplace_back(radii[ring] * std::cos(angle), radii[ring] * std::sin(angle));
    }
  }
  return points;
}

}  // namespace

FastNormalSampler::FastNormalSampler(uint64_t seed) : table_(&InverseNormalTable()) {
  uint64_t x = seed;
  for (auto& s : state_) s = SplitMix64(&x);
}

uint64_t FastNormalSampler::NextBits() {
  auto rotl = [](uint64_t v, int k) { return (v << k) | (v >> (64 - k)); };
  const uint64_t result = rotl(state_[1] * 5, 7) * 9;
  const uint64_t t = state_[1] << 17;
  state_[2] ^= state_[0];
  state_[3] ^= state_[1];
  state_[1] ^= state_[2];
  state_[0] ^= state_[3];
  state_[2] ^= t;
  state_[3] = rotl(state_[3], 45);
  return result;
}

float FastNormalSampler::Next() {
  if (remaining_ == 0) {
    buffer_ = NextBits();
    remaining_ = 4;
  }
  const float v = (*table_)[buffer_ & 0xFFFF];
  buffer_ >>= 16;
  --remaining_;
  return v;
}

AppearanceModel::AppearanceModel(const AppearanceModelOptions& options) : options_(options) {
  LONGMAP_CHECK(options.num_basis >= 1, "appearance model needs basis functions");
  const std::vector<Eigen::Vector2d> points = BriskPattern();
  LONGMAP_CHECK(points.size() == kPatternPoints, "BRISK pattern has 60 points");
  // The 512 shortest pairs (BRISK's short-distance pairs), ties by index.
  std::vector<std::pair<double, std::array<uint8_t, 2>>> all;
  for (int a = 0; a < kPatternPoints; ++a) {
    for (int b = a + 1; b < kPatternPoints; ++b) {
      all.push_back({(points[a] - points[b]).norm(), {static_cast<uint8_t>(a), static_cast<uint8_t>(b)}});
    }
  }
  std::stable_sort(all.begin(), all.end(),
                   [](const auto& x, const auto& y) { return x.first < y.first; });
  for (int j = 0; j < loc::kDescriptorBits; ++j) pairs_.push_back(all[j].second);

  FastNormalSampler rng(options.seed);
  basis_.resize(kPatternPoints, options.num_basis);
  const double log_min = std::log(2.0 * M_PI / options.max_wavelength_px);
  const double log_max = std::log(2.0 * M_PI / options.min_wavelength_px);
  const double omega_min = std::exp(log_min);
  for (int k = 0; k < options.num_basis; ++k) {
    const double omega = std::exp(log_min + (log_max - log_min) * rng.NextUniform());
    const double direction = 2.0 * M_PI * rng.NextUniform();
    const double phase = 2.0 * M_PI * rng.NextUniform();
    const double amplitude = std::pow(omega / omega_min, -options.spectrum_exponent);
    const Eigen::Vector2d w(omega * std::cos(direction), omega * std::sin(direction));
    for (int p = 0; p < kPatternPoints; ++p) {
      basis_(p, k) = static_cast<float>(amplitude * std::cos(w.dot(points[p]) + phase));
    }
  }
  // Normalize so the patch's random part has unit variance per point on average.
  const double scale = std::sqrt(basis_.squaredNorm() / kPatternPoints);
  basis_ /= static_cast<float>(scale);
  profile_.resize(kPatternPoints);
  for (int p = 0; p < kPatternPoints; ++p) {
    // A Gaussian blob of radius ~5 px: centre brighter than the outer ring.
    profile_[p] = static_cast<float>(options.profile_bias * std::exp(-points[p].squaredNorm() / 50.0));
  }
}

void AppearanceModel::SampleLandmark(FastNormalSampler* rng, float* coefficients) const {
  for (int k = 0; k < options_.num_basis; ++k) coefficients[k] = rng->Next();
}

void AppearanceModel::ObserveTrack(const float* coefficients, int count, double noise_scale,
                                   FastNormalSampler* rng, loc::Descriptor* out) const {
  const int k = options_.num_basis;
  const float rho = static_cast<float>(options_.drift_correlation);
  const float innovation = static_cast<float>(noise_scale * options_.drift_sigma *
                                              std::sqrt(1.0 - options_.drift_correlation * options_.drift_correlation));
  const float drift0 = static_cast<float>(noise_scale * options_.drift_sigma);
  const float noise = static_cast<float>(noise_scale * options_.noise_sigma);
  Eigen::MatrixXf c(k, count);
  Eigen::VectorXf drift(k);
  for (int i = 0; i < k; ++i) drift[i] = drift0 * rng->Next();  // stationary start
  for (int o = 0; o < count; ++o) {
    for (int i = 0; i < k; ++i) {
      if (o > 0) drift[i] = rho * drift[i] + innovation * rng->Next();
      c(i, o) = coefficients[i] + drift[i] + noise * rng->Next();
    }
  }
  Render(c, rng, noise_scale, out);
}

void AppearanceModel::Render(const Eigen::MatrixXf& coefficients, FastNormalSampler* rng,
                             double noise_scale, loc::Descriptor* out) const {
  Eigen::MatrixXf intensity = basis_ * coefficients;  // 60 x n
  const float pixel_noise = static_cast<float>(noise_scale * options_.pixel_noise);
  for (Eigen::Index o = 0; o < intensity.cols(); ++o) {
    float* col = intensity.col(o).data();
    for (int p = 0; p < kPatternPoints; ++p) col[p] += profile_[p] + pixel_noise * rng->Next();
    loc::Descriptor& d = out[o];
    for (int byte = 0; byte < loc::kDescriptorBytes; ++byte) {
      uint8_t v = 0;
      for (int bit = 0; bit < 8; ++bit) {
        const auto& pair = pairs_[8 * byte + bit];
        v |= static_cast<uint8_t>((col[pair[0]] > col[pair[1]]) << bit);
      }
      d.bytes[byte] = v;
    }
  }
}

}  // namespace longmap::sim
