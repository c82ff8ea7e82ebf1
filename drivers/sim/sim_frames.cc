#include "drivers/sim/sim_frames.h"

#include <cstdio>
#include <utility>

#include "shared/sim/sim_rig.h"

namespace longmap::drivers::sim {

core::Status CitySimOptions::Validate() const {
  LONGMAP_RETURN_IF_ERROR(dataset.Validate());
  if (session < 0 || session >= dataset.sessions) {
    return core::InvalidArgument(
        "sim: session must be in [0, sessions = " + std::to_string(dataset.sessions) + "), got " +
        std::to_string(session));
  }
  return {};
}

CitySimFrames::CitySimFrames(CitySimOptions options, std::unique_ptr<longmap::sim::City> city)
    : options_(std::move(options)), city_(std::move(city)) {}

core::Expected<std::unique_ptr<CitySimFrames>> CitySimFrames::Create(
    const CitySimOptions& options) {
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  const longmap::sim::CityDatasetOptions& d = options.dataset;
  LONGMAP_ASSIGN_OR_RETURN(longmap::sim::City city, longmap::sim::BuildCity(d.city, d.seed));
  std::unique_ptr<CitySimFrames> frames(
      new CitySimFrames(options, std::make_unique<longmap::sim::City>(std::move(city))));
  frames->renderer_ = std::make_unique<longmap::sim::SessionRenderer>(
      &frames->city_->world, longmap::sim::DefaultSimRig(d.stereo), d.render);
  LONGMAP_ASSIGN_OR_RETURN(frames->session_,
                           longmap::sim::MakeCitySession(*frames->city_, d, options.session,
                                                         frames->renderer_->rig().imu));
  const longmap::sim::SessionInput& input = frames->session_.input;
  LONGMAP_RETURN_IF_ERROR(d.session.Validate());
  LONGMAP_RETURN_IF_ERROR(input.appearance.Validate());
  frames->shadows_ =
      std::make_unique<longmap::sim::SunVisibility>(frames->renderer_->Shadows(input, d.session));
  frames->exposure_ = std::make_unique<longmap::sim::AutoExposure>(d.session.sensor);
  // As SessionRenderer::Write: over the trajectory's duration.
  frames->frame_times_ = frames->renderer_->FrameTimes(input.t0_ns, input.trajectory->duration_s());
  return frames;
}

std::string CitySimFrames::Describe() const {
  char text[160];
  std::snprintf(text, sizeof(text), "sim city seed %llu, session %d of %d, %g s, %s",
                static_cast<unsigned long long>(options_.dataset.seed), options_.session,
                options_.dataset.sessions, options_.dataset.duration_s,
                options_.dataset.stereo ? "stereo" : "mono");
  return text;
}

std::vector<cv::Mat> CitySimFrames::Render(size_t index) {
  LONGMAP_CHECK(index < frame_times_.size(), "sim frame index out of range");
  return renderer_->RenderFrame(session_.input, frame_times_[index], options_.dataset.session,
                                shadows_.get(), exposure_.get(), static_cast<int64_t>(index));
}

}  // namespace longmap::drivers::sim
