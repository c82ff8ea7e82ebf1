#pragma once

// Writes one simulated session as an ASL / EuRoC dataset (io/asl_dataset_writer.h): renders every
// camera at every frame time along a trajectory, runs the sensor model (auto exposure metered on
// cam0 and shared by the rig, like hardware-synchronized stereo), and streams images, IMU samples
// and ground truth to the writer. PNG encoding runs on its own thread, overlapping the rendering
// of the next frame; the output bytes do not depend on that (frames are written in order).

#include <cstdint>
#include <string>
#include <vector>

#include "shared/core/progress.h"
#include "shared/core/status.h"
#include "shared/core/time.h"
#include "shared/io/trajectory.h"
#include "shared/sensors/imu.h"
#include "shared/sensors/rig.h"
#include "shared/sim/appearance.h"
#include "shared/sim/imu_synth.h"
#include "shared/sim/renderer.h"
#include "shared/sim/sensor_model.h"
#include "shared/sim/trajectory.h"
#include "shared/sim/world.h"

namespace longmap::sim {

struct SessionOptions {
  int motion_blur_samples = 1;     // > 1: average this many renders spread over the exposure
  double exposure_time_s = 0.004;  // exposure window for motion blur
  double shadow_texel_m = 0.05;    // sun visibility map resolution (sun_visibility.h)
  int png_compression = 1;         // zlib level of the PNGs (1: fast; the data is noisy anyway)
  SensorOptions sensor;

  core::Status Validate() const;
};

// What a session consists of; the trajectory gives the frame poses (time in seconds since
// t0_ns), `imu` and `ground_truth` are written as they are (synthesized or copied).
struct SessionInput {
  const Trajectory* trajectory = nullptr;
  core::TimeNs t0_ns = 0;
  std::vector<sensors::ImuSample> imu;
  io::Trajectory ground_truth;
  Appearance appearance;
  uint64_t noise_seed = 0;
};

struct SessionSummary {
  int64_t frames = 0;  // per camera
  int64_t images = 0;  // over all cameras
  int64_t imu_samples = 0;
  double distance_m = 0.0;           // path length of the ground truth
  double seconds = 0.0;              // wall time of writing the session
  double render_ms_per_image = 0.0;  // wall time of rendering + developing, per image
};

// EuRoC ground truth rows from synthesized samples.
io::Trajectory ToGroundTruthTrajectory(const std::vector<GroundTruthSample>& samples);

class SessionRenderer {
 public:
  // Precomputes the rays of the rig's cameras; `world` must outlive this.
  SessionRenderer(const World* world, sensors::Rig rig, const RenderOptions& options);

  const sensors::Rig& rig() const { return rig_; }
  const Renderer& renderer() const { return renderer_; }

  // The frame times of a session of `duration_s` (camera clock, at cam0's rate).
  std::vector<core::TimeNs> FrameTimes(core::TimeNs t0_ns, double duration_s) const;

  // Writes the dataset to `root` (created, or an existing dataset replaced on success).
  core::Expected<SessionSummary> Write(const std::string& root, const SessionInput& input,
                                       const SessionOptions& options,
                                       core::ProgressReporter* progress = nullptr) const;

  // The sun visibility map of the session's appearance, shared by all its frames.
  SunVisibility Shadows(const SessionInput& input, const SessionOptions& options) const;

  // One developed frame of every camera at camera time t_ns. Write renders a session as
  // RenderFrame(input, FrameTimes(input.t0_ns, duration)[k], options, &shadows, &exposure, k)
  // for k = 0, 1, ... with one AutoExposure(options.sensor) carried from frame to frame, so
  // doing the same reproduces its images pixel for pixel (drivers/sim does, live).
  std::vector<cv::Mat> RenderFrame(const SessionInput& input, core::TimeNs t_ns,
                                   const SessionOptions& options, const SunVisibility* shadows,
                                   AutoExposure* exposure, int64_t frame_index) const;

 private:
  const World* world_;
  sensors::Rig rig_;
  Renderer renderer_;
};

}  // namespace longmap::sim
