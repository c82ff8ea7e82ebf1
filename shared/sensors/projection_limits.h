#pragma once

// Limits of the projection domains shared by the camera models (see each model's header).

namespace longmap::sensors {

// Smallest z (in the units of p_C) that the pinhole-type models (pinhole-radtan, fov) project;
// for a unit bearing that is 6e-7 deg short of 90 deg off the optical axis.
inline constexpr double kMinProjectionDepth = 1e-8;

// Smallest |p_C| the equidistant model projects (it has no z limit: it goes beyond 90 deg).
inline constexpr double kMinEquidistantNorm = 1e-8;

}  // namespace longmap::sensors
