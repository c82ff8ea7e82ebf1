#pragma once

// The camera's electronics: exposure (fixed, or auto-exposure that follows the scene with a lag
// like a real AE loop), vignetting, a tone curve, shot and read noise, 8-bit quantization. Noise
// comes from a counter-based hash of (key, pixel): a frame's noise does not depend on threads.

#include <cstdint>

#include <opencv2/core.hpp>

#include "shared/core/status.h"
#include "shared/sim/appearance.h"
#include "shared/sim/renderer.h"

namespace longmap::sim {

struct SensorOptions {
  double read_noise_dn = 1.2;           // read noise sigma, DN (8-bit)
  double shot_noise_var_per_dn = 0.03;  // shot noise variance per DN of signal, DN^2 / DN
  bool auto_exposure = true;            // else `exposure` is used for every frame
  double exposure = 1.0;                // radiance-to-full-scale factor without auto exposure
  double target_mean = 0.36;     // auto exposure: mean exposed signal, fraction of full scale
  double ae_rate = 0.35;         // auto exposure: fraction of the log error fixed per frame
  double vignetting = 0.3;       // fractional signal loss at the image corners
  double response_gamma = 0.85;  // tone curve: DN = 255 * signal^(response_gamma * gamma)

  core::Status Validate() const;
};

class AutoExposure {
 public:
  explicit AutoExposure(const SensorOptions& options) : options_(options) {}
  // The exposure for a frame whose radiance image has mean `mean_radiance`: the first frame is
  // exposed correctly, later ones move a fraction of the way (in log) to the target.
  double Update(double mean_radiance);
  double exposure() const { return exposure_; }

 private:
  SensorOptions options_;
  double exposure_ = 0.0;
  bool initialized_ = false;
};

// Mean radiance of the image (what the auto exposure meters).
double MeanRadiance(const RadianceImage& image);

// The 8-bit image (CV_8UC1) of `image` at `exposure`, with noise keyed by `noise_key` (rows
// shared among `num_threads` threads; the result does not depend on it).
cv::Mat Develop(const RadianceImage& image, double exposure, const Appearance& appearance,
                const SensorOptions& options, uint64_t noise_key, int num_threads = 1);

}  // namespace longmap::sim
