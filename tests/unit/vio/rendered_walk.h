#pragma once

// A short walk through a small simulated city (2 x 2 streets): standing still, then under way,
// with the sim rig at half resolution (376x240) so that its frames render in seconds, and the
// IMU synthesized along it. The fixture of the tests that run the real front end on rendered
// images (rendered_nuisance_test, odometry_test).

#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "shared/core/time.h"
#include "shared/sensors/rig.h"
#include "shared/sim/city.h"
#include "shared/sim/imu_synth.h"
#include "shared/sim/session.h"
#include "shared/sim/walk_trajectory.h"

namespace longmap::vio::testing {

struct RenderedWalkOptions {
  double duration_s = 4.5;  // of the whole walk (s)
  double still_s = 1.0;     // standing at the start (s): long enough for a static start
  double ramp_s = 1.0;      // accelerating to walking speed (s)
  uint64_t seed = 5;        // city, route, IMU noise and image noise
};

struct RenderedWalk {
  static constexpr core::TimeNs kT0Ns = 1'000'000'000'000;

  std::unique_ptr<sim::City> city;
  std::unique_ptr<sim::WalkTrajectory> walk;
  sensors::Rig rig;
  sim::ImuData imu;         // samples and the ground truth at each
  sim::SessionInput input;  // what renders it (appearance and image noise set)
  std::vector<core::TimeNs> frame_times;

  // The frames rendered as sim::SessionRenderer::Write would (one AutoExposure carried along).
  std::vector<std::vector<cv::Mat>> RenderAll(const sim::SessionOptions& options) const;
};

// Errors come out as gtest failures; the result is then partly empty.
RenderedWalk MakeRenderedWalk(const RenderedWalkOptions& options);

}  // namespace longmap::vio::testing
