#pragma once

// What the sim source plays: one simulated session as data (rig, every IMU sample, the frame
// times, ground truth) plus a renderer that develops its frames one at a time, in order. The
// source renders on its own thread from this interface; CitySimFrames is session k of
// `longmap sim city`, and tests put small fakes (or deliberately slow renderers) behind it.
//
// Times are the session's own clock (ns since the epoch, like the dataset's files): IMU samples
// on the IMU clock, frames on the camera clock (t_imu = t_cam + rig.time_offset_ns).

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "shared/core/status.h"
#include "shared/core/time.h"
#include "shared/io/trajectory.h"
#include "shared/sensors/imu.h"
#include "shared/sensors/rig.h"
#include "shared/sim/city.h"
#include "shared/sim/city_dataset.h"
#include "shared/sim/session.h"
#include "shared/sim/sun_visibility.h"

namespace longmap::drivers::sim {

class SimFrames {
 public:
  virtual ~SimFrames() = default;
  // For messages: "sim city seed 1, session 0 of 4, 2 s, stereo".
  virtual std::string Describe() const = 0;
  virtual const sensors::Rig& rig() const = 0;
  virtual const std::vector<sensors::ImuSample>& imu() const = 0;    // strictly increasing
  virtual const std::vector<core::TimeNs>& frame_times() const = 0;  // strictly increasing
  // T_W_I per IMU sample (EuRoC ground truth); may be empty.
  virtual const io::Trajectory& ground_truth() const = 0;
  // Frame `index` of every rig camera (CV_8UC1, the calibrated size). Called from one thread
  // with increasing indices; indices may be skipped (frames a live source dropped).
  virtual std::vector<cv::Mat> Render(size_t index) = 0;
};

// Which session of which city: exactly the options of `longmap sim city` plus the session index.
struct CitySimOptions {
  longmap::sim::CityDatasetOptions dataset;  // seed, sessions, duration_s, stereo, route, ...
  int session = 0;                           // in [0, dataset.sessions)

  core::Status Validate() const;
};

// Session `session` of GenerateCityDataset(dir, dataset): the same images pixel for pixel and the
// same IMU samples bit for bit, as long as every frame is rendered. The auto exposure carries
// from rendered frame to rendered frame; a skipped frame does not update it, so after a skip the
// exposure (and so the pixels) may differ slightly from the dataset's.
class CitySimFrames final : public SimFrames {
 public:
  // Builds the city (textures: seconds), plans the session and precomputes its shadows.
  static core::Expected<std::unique_ptr<CitySimFrames>> Create(const CitySimOptions& options);

  std::string Describe() const override;
  const sensors::Rig& rig() const override { return renderer_->rig(); }
  const std::vector<sensors::ImuSample>& imu() const override { return session_.input.imu; }
  const std::vector<core::TimeNs>& frame_times() const override { return frame_times_; }
  const io::Trajectory& ground_truth() const override { return session_.input.ground_truth; }
  std::vector<cv::Mat> Render(size_t index) override;

  const CitySimOptions& options() const { return options_; }
  const longmap::sim::CitySession& session() const { return session_; }

 private:
  CitySimFrames(CitySimOptions options, std::unique_ptr<longmap::sim::City> city);

  CitySimOptions options_;
  std::unique_ptr<longmap::sim::City> city_;  // the renderer points into its world
  std::unique_ptr<longmap::sim::SessionRenderer> renderer_;
  longmap::sim::CitySession session_;
  std::unique_ptr<longmap::sim::SunVisibility> shadows_;
  std::unique_ptr<longmap::sim::AutoExposure> exposure_;
  std::vector<core::TimeNs> frame_times_;
};

}  // namespace longmap::drivers::sim
