#include "shared/sim/sensor_model.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "shared/sim/noise.h"
#include "shared/sim/parallel.h"

namespace longmap::sim {

core::Status SensorOptions::Validate() const {
  if (!(read_noise_dn >= 0.0 && shot_noise_var_per_dn >= 0.0)) {
    return core::InvalidArgument("sensor noise must be >= 0");
  }
  if (!(exposure > 0.0 && target_mean > 0.0 && target_mean < 1.0)) {
    return core::InvalidArgument("sensor exposure must be > 0 and target_mean in (0, 1), got " +
                                 std::to_string(exposure) + ", " + std::to_string(target_mean));
  }
  if (!(ae_rate > 0.0 && ae_rate <= 1.0)) {
    return core::InvalidArgument("sensor ae_rate must be in (0, 1], got " +
                                 std::to_string(ae_rate));
  }
  if (!(vignetting >= 0.0 && vignetting < 1.0 && response_gamma > 0.0)) {
    return core::InvalidArgument("sensor vignetting must be in [0, 1) and response_gamma > 0");
  }
  return core::Status::Ok();
}

double AutoExposure::Update(double mean_radiance) {
  const double wanted = options_.target_mean / std::max(mean_radiance, 1e-4);
  if (!initialized_) {
    exposure_ = wanted;
    initialized_ = true;
  } else {
    exposure_ *= std::pow(wanted / exposure_, options_.ae_rate);
  }
  exposure_ = std::clamp(exposure_, 0.02, 50.0);
  return exposure_;
}

double MeanRadiance(const RadianceImage& image) {
  double sum = 0.0;
  for (float r : image.radiance) sum += r;
  return image.radiance.empty() ? 0.0 : sum / static_cast<double>(image.radiance.size());
}

cv::Mat Develop(const RadianceImage& image, double exposure, const Appearance& appearance,
                const SensorOptions& options, uint64_t noise_key, int num_threads) {
  cv::Mat out(image.height, image.width, CV_8UC1);
  const float cx = 0.5f * static_cast<float>(image.width - 1);
  const float cy = 0.5f * static_cast<float>(image.height - 1);
  const float inv_r2_max = 1.0f / (cx * cx + cy * cy);
  const float vignetting = static_cast<float>(options.vignetting);
  const float exponent = static_cast<float>(options.response_gamma * appearance.gamma);
  const float read_var = static_cast<float>(options.read_noise_dn * options.read_noise_dn);
  const float shot_var = static_cast<float>(options.shot_noise_var_per_dn);
  const float gain = static_cast<float>(exposure);
  // The tone curve and the noise sigma as tables: std::pow per pixel would cost more than the
  // rest of the sensor model together.
  constexpr int kLutSize = 4096;
  float tone[kLutSize + 1];
  for (int i = 0; i <= kLutSize; ++i) {
    tone[i] = 255.0f * std::pow(static_cast<float>(i) / kLutSize, exponent);
  }
  float sigma[256];
  for (int i = 0; i < 256; ++i) sigma[i] = std::sqrt(read_var + shot_var * static_cast<float>(i));
  ParallelFor(image.height, num_threads, 16, [&](int row_begin, int row_end) {
    for (int y = row_begin; y < row_end; ++y) {
      uint8_t* row = out.ptr<uint8_t>(y);
      const float dy = static_cast<float>(y) - cy;
      for (int x = 0; x < image.width; ++x) {
        const size_t p = static_cast<size_t>(y) * image.width + x;
        const float dx = static_cast<float>(x) - cx;
        // Natural vignetting, approximated as quadratic in the distance from the image centre.
        const float falloff = 1.0f - vignetting * (dx * dx + dy * dy) * inv_r2_max;
        const float signal = std::clamp(image.radiance[p] * gain * falloff, 0.0f, 1.0f);
        const float f = signal * kLutSize;
        const int i = std::min(static_cast<int>(f), kLutSize - 1);
        const float dn = tone[i] + (tone[i + 1] - tone[i]) * (f - static_cast<float>(i));
        // N(0, 1) from 4 uniform 16-bit slices of one hash (Irwin-Hall: sum of 4 has variance 1/3).
        const uint64_t h = Hash(noise_key, p);
        const float sum = static_cast<float>((h & 0xFFFF) + ((h >> 16) & 0xFFFF) +
                                             ((h >> 32) & 0xFFFF) + (h >> 48)) *
                          (1.0f / 65536.0f);
        const float gaussian = (sum - 2.0f) * 1.7320508f;
        const float noisy = dn + gaussian * sigma[static_cast<int>(dn)];
        row[x] = static_cast<uint8_t>(std::clamp(noisy, 0.0f, 255.0f) + 0.5f);
      }
    }
  });
  return out;
}

}  // namespace longmap::sim
