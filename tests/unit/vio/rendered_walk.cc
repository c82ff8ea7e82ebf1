#include "tests/unit/vio/rendered_walk.h"

#include <gtest/gtest.h>

#include "shared/sim/route.h"
#include "shared/sim/sim_rig.h"

namespace longmap::vio::testing {

RenderedWalk MakeRenderedWalk(const RenderedWalkOptions& options) {
  RenderedWalk out;
  sim::CityOptions city_options;
  city_options.streets_x = 2;
  city_options.streets_y = 2;
  core::Expected<sim::City> city = sim::BuildCity(city_options, options.seed);
  EXPECT_TRUE(city.ok()) << city.status().ToString();
  if (!city.ok()) return out;
  out.city = std::make_unique<sim::City>(std::move(city).value());
  sim::WalkOptions walk_options;
  walk_options.still_s = options.still_s;
  walk_options.ramp_s = options.ramp_s;
  const sim::Route route =
      sim::PlanRoute(*out.city, 0, sim::RouteMode::kOwn,
                     sim::WalkTrajectory::RequiredRouteLength(options.duration_s, walk_options),
                     1.2, options.seed);
  core::Expected<sim::WalkTrajectory> walk =
      sim::WalkTrajectory::Create(route.polyline, options.duration_s, walk_options, options.seed);
  EXPECT_TRUE(walk.ok()) << walk.status().ToString();
  if (!walk.ok()) return out;
  out.walk = std::make_unique<sim::WalkTrajectory>(std::move(walk).value());
  out.rig = sim::HalfResolutionSimRig(/*stereo=*/true);
  out.imu = sim::SynthesizeImu(*out.walk, out.rig.imu, RenderedWalk::kT0Ns, sim::ImuSynthOptions{},
                               options.seed);
  out.input.trajectory = out.walk.get();
  out.input.t0_ns = RenderedWalk::kT0Ns;
  out.input.appearance = sim::Appearance::FromChange(0.0, options.seed);
  out.input.noise_seed = options.seed;
  const sim::SessionRenderer renderer(&out.city->world, out.rig, sim::RenderOptions{});
  out.frame_times = renderer.FrameTimes(RenderedWalk::kT0Ns, options.duration_s);
  return out;
}

std::vector<std::vector<cv::Mat>> RenderedWalk::RenderAll(
    const sim::SessionOptions& options) const {
  const sim::SessionRenderer renderer(&city->world, rig, sim::RenderOptions{});
  const sim::SunVisibility shadows = renderer.Shadows(input, options);
  sim::AutoExposure exposure(options.sensor);
  std::vector<std::vector<cv::Mat>> frames;
  for (size_t k = 0; k < frame_times.size(); ++k) {
    frames.push_back(renderer.RenderFrame(input, frame_times[k], options, &shadows, &exposure,
                                          static_cast<int64_t>(k)));
  }
  return frames;
}

}  // namespace longmap::vio::testing
