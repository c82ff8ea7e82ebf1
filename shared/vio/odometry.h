#pragma once

// The VIO engine (OpenVINS' VioManager: feed_measurement_imu / feed_measurement_camera): the one
// entry point that the daemon's VIO thread, `longmap ingest` and the VIO benchmark call. It owns
// the visual front end (visual_frontend.h) and the estimator (vio_estimator.h) and the glue
// between them, so what is measured offline is what runs on the robot:
//   - every IMU sample goes to both, under one rule: a sample that is not finite, or not after
//     the last one taken, is refused with an error and reaches neither (the engine is unchanged,
//     so a caller may count it and go on);
//   - a frame's images go through the front end into the estimator;
//   - after a tracking frame the estimator's gyro bias goes back to the front end for the next
//     frame's rotation prediction;
//   - stereo or mono is one option (use_stereo): the engine runs on camera 0, plus camera 1 for
//     stereo; further cameras of the rig are not used.
// Synchronous and single-threaded; threads, queues and back-pressure belong to the caller.

#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "shared/core/status.h"
#include "shared/core/time.h"
#include "shared/features/feature_tracker.h"
#include "shared/sensors/imu.h"
#include "shared/sensors/rig.h"
#include "shared/vio/initializer.h"
#include "shared/vio/vio_estimator.h"
#include "shared/vio/vio_types.h"
#include "shared/vio/visual_frontend.h"

namespace longmap::vio {

// The `vio:` options tree (odometry_options_io.h reads it from yaml).
struct OdometryOptions {
  bool use_stereo = true;  // false: camera 0 alone (mono VIO), even on a stereo rig
  VisualFrontendOptions frontend;
  VioEstimatorOptions estimator;
  InitializerOptions init;

  core::Status Validate() const;
};

struct OdometryTiming {
  double frontend_ms = 0.0;   // tracking + stereo matching, wall time (the engine's clock)
  double estimator_ms = 0.0;  // VioEstimator::AddFrame, wall time
  // The same as CPU time of the calling thread: on a machine shared with other work the wall
  // time measures the neighbours too, this does not (work OpenCV hands to its own threads is not
  // in it: run OpenCV single-threaded, cv::setNumThreads(1), for a per-core figure).
  double frontend_cpu_ms = 0.0;
  double estimator_cpu_ms = 0.0;

  double total_ms() const { return frontend_ms + estimator_ms; }
  double total_cpu_ms() const { return frontend_cpu_ms + estimator_cpu_ms; }
};

struct OdometryResult {
  VioResult vio;  // the state at the frame
  OdometryTiming timing;
  features::FrameFeatures features;  // camera 0's tracks in this frame (ids, pixels, bearings,
                                     // track lengths); empty for AddObservations
  StereoFeatures stereo;             // their camera-1 matches (empty without stereo)
};

class Odometry {
 public:
  // `clock` times the frames (OdometryTiming's wall times, VioResult::timing); nullptr: the
  // host's monotonic clock. Errors: invalid rig or options.
  static core::Expected<std::unique_ptr<Odometry>> Create(const sensors::Rig& rig,
                                                          const OdometryOptions& options,
                                                          const core::Clock* clock = nullptr);

  // Samples in time order, before the frames they cover (the file comment says which it refuses).
  core::Status AddImu(const sensors::ImuSample& sample);
  // images[c] is rig camera c (CV_8UC1, that camera's size; with use_stereo off only images[0]
  // is read); t_ns on the IMU clock (the rig's time offset applied), after the previous frame's.
  // Errors: too few images, an image of the wrong size or type, a time not after the previous
  // frame's; the engine is then unchanged.
  core::Expected<OdometryResult> AddFrame(core::TimeNs t_ns, const std::vector<cv::Mat>& images);
  // A frame whose tracks come from elsewhere (a simulator's projections, another front end),
  // straight into the estimator (OpenVINS' feed_measurement_simulation): frame.cameras has one
  // list per camera of rig().
  core::Expected<OdometryResult> AddObservations(const FrameObservations& frame);
  // The work a keyframe leaves for later (VioEstimator::RunPendingWork): a real-time caller runs
  // it right after publishing a keyframe's result, so that no frame's latency carries it;
  // otherwise the next frame runs it first.
  void RunPendingWork();

  // The rig the engine runs on: camera 0, plus camera 1 with use_stereo.
  const sensors::Rig& rig() const { return rig_; }
  int num_resets() const { return estimator_.num_resets(); }

 private:
  Odometry(const sensors::Rig& rig, const core::Clock* clock,
           std::unique_ptr<VisualFrontend> frontend, VioEstimator estimator);
  core::Status CheckImages(core::TimeNs t_ns, const std::vector<cv::Mat>& images) const;
  // The estimator's step of a frame, timed into *result, and the gyro-bias hand-off.
  core::Status Estimate(const FrameObservations& frame, OdometryResult* result);

  sensors::Rig rig_;
  const core::Clock* clock_;
  std::unique_ptr<VisualFrontend> frontend_;
  VioEstimator estimator_;
};

}  // namespace longmap::vio
