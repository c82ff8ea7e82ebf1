#pragma once

// What changes between sessions of the same city: illumination and a fraction of replaced
// surfaces. One knob, change in [0, 1], drives all of it (the paper's "months later"): 0 is the
// reference session; 1 moves the sun by ~110 degrees of azimuth and lowers it, darkens and
// re-grades the image (gain, gamma) and swaps the texture of every changeable surface (posters,
// shop signs) whose change_key is below the knob.

#include <cstdint>

#include <Eigen/Core>

#include "shared/core/status.h"

namespace longmap::sim {

struct Appearance {
  double change = 0.0;  // in [0, 1]; materials with change_key < change swap
  Eigen::Vector3d sun_direction_W{0.45, 0.30, 0.84};  // unit, towards the sun
  double sun_irradiance = 0.85;                       // direct light on a surface facing the sun
  double ambient_irradiance = 0.42;                   // sky light on an upward surface
  double sky_radiance = 1.6;  // the sky itself (brighter than any wall: saturates)
  double gain = 1.0;          // global illumination scale
  double gamma = 1.0;         // extra tone curve exponent applied after exposure

  core::Status Validate() const;

  // The appearance of a session with change `change` in the city of `seed`.
  static Appearance FromChange(double change, uint64_t seed);
};

}  // namespace longmap::sim
