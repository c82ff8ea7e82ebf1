#include "shared/vio/odometry.h"

#include <algorithm>
#include <string>
#include <utility>

#include "shared/core/resource_usage.h"

namespace longmap::vio {
namespace {

// The rig the engine runs on: camera 0, plus camera 1 for stereo (the front end reads no further
// cameras, and a map vertex has one frame per camera of its mission's rig).
sensors::Rig EngineRig(const sensors::Rig& rig, bool use_stereo) {
  sensors::Rig out = rig;
  const size_t keep = std::min<size_t>(rig.cameras.size(), use_stereo ? 2 : 1);
  out.cameras.erase(out.cameras.begin() + static_cast<std::ptrdiff_t>(keep), out.cameras.end());
  return out;
}

}  // namespace

core::Status OdometryOptions::Validate() const {
  LONGMAP_RETURN_IF_ERROR(frontend.Validate().WithContext("OdometryOptions.frontend"));
  return ValidateEstimatorOptions(estimator, init).WithContext("OdometryOptions");
}

core::Expected<std::unique_ptr<Odometry>> Odometry::Create(const sensors::Rig& rig,
                                                           const OdometryOptions& options,
                                                           const core::Clock* clock) {
  LONGMAP_RETURN_IF_ERROR(rig.Validate());
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  const sensors::Rig engine_rig = EngineRig(rig, options.use_stereo);
  if (clock == nullptr) clock = &core::MonotonicClock::Instance();
  LONGMAP_ASSIGN_OR_RETURN(std::unique_ptr<VisualFrontend> frontend,
                           VisualFrontend::Create(engine_rig, options.frontend));
  LONGMAP_ASSIGN_OR_RETURN(
      VioEstimator estimator,
      VioEstimator::Create(engine_rig, options.estimator, options.init, clock));
  return std::unique_ptr<Odometry>(
      new Odometry(engine_rig, clock, std::move(frontend), std::move(estimator)));
}

Odometry::Odometry(const sensors::Rig& rig, const core::Clock* clock,
                   std::unique_ptr<VisualFrontend> frontend, VioEstimator estimator)
    : rig_(rig), clock_(clock), frontend_(std::move(frontend)), estimator_(std::move(estimator)) {}

core::Status Odometry::AddImu(const sensors::ImuSample& sample) {
  // The estimator's check is the rule; the front end takes only what the estimator took.
  LONGMAP_RETURN_IF_ERROR(estimator_.AddImu(sample));
  frontend_->AddImu(sample);
  return core::Status::Ok();
}

core::Status Odometry::CheckImages(core::TimeNs t_ns, const std::vector<cv::Mat>& images) const {
  if (images.size() < rig_.cameras.size()) {
    return core::InvalidArgument("Odometry::AddFrame: t_ns=" + std::to_string(t_ns) + ": " +
                                 std::to_string(images.size()) + " images, need " +
                                 std::to_string(rig_.cameras.size()));
  }
  for (size_t c = 0; c < rig_.cameras.size(); ++c) {
    const sensors::Camera& camera = rig_.cameras[c].camera;
    const cv::Mat& image = images[c];
    if (image.type() != CV_8UC1 || image.cols != camera.width() || image.rows != camera.height()) {
      return core::InvalidArgument(
          "Odometry::AddFrame: t_ns=" + std::to_string(t_ns) + ": image " + std::to_string(c) +
          " is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
          (image.type() == CV_8UC1 ? "" : " and not 8-bit grey") + ", the calibration of " +
          rig_.cameras[c].label + " says " + std::to_string(camera.width()) + "x" +
          std::to_string(camera.height()) + " grey");
    }
  }
  return core::Status::Ok();
}

core::Expected<OdometryResult> Odometry::AddFrame(core::TimeNs t_ns,
                                                  const std::vector<cv::Mat>& images) {
  LONGMAP_RETURN_IF_ERROR(CheckImages(t_ns, images));
  OdometryResult result;
  const core::TimeNs cpu_start_ns = core::ThreadCpuNs();
  const core::TimeNs start_ns = clock_->NowNs();
  LONGMAP_ASSIGN_OR_RETURN(const FrameObservations observations, frontend_->Process(t_ns, images));
  result.timing.frontend_ms = core::NsToMilliseconds(clock_->NowNs() - start_ns);
  result.timing.frontend_cpu_ms = core::NsToMilliseconds(core::ThreadCpuNs() - cpu_start_ns);
  LONGMAP_RETURN_IF_ERROR(Estimate(observations, &result));
  result.features = frontend_->left();
  result.stereo = frontend_->right();
  return result;
}

core::Expected<OdometryResult> Odometry::AddObservations(const FrameObservations& frame) {
  OdometryResult result;
  LONGMAP_RETURN_IF_ERROR(Estimate(frame, &result));
  return result;
}

core::Status Odometry::Estimate(const FrameObservations& frame, OdometryResult* result) {
  const core::TimeNs cpu_start_ns = core::ThreadCpuNs();
  const core::TimeNs start_ns = clock_->NowNs();
  LONGMAP_ASSIGN_OR_RETURN(result->vio, estimator_.AddFrame(frame));
  result->timing.estimator_ms = core::NsToMilliseconds(clock_->NowNs() - start_ns);
  result->timing.estimator_cpu_ms = core::NsToMilliseconds(core::ThreadCpuNs() - cpu_start_ns);
  // For the next frame's rotation prediction (visual_frontend.h says what an uncorrected bias
  // costs).
  if (result->vio.status == VioStatus::kTracking) {
    frontend_->SetGyroBias(result->vio.state.gyro_bias);
  }
  return core::Status::Ok();
}

void Odometry::RunPendingWork() { estimator_.RunPendingWork(); }

}  // namespace longmap::vio
