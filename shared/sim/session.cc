#include "shared/sim/session.h"

#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>

#include "shared/io/asl_dataset_writer.h"
#include "shared/sim/noise.h"

namespace longmap::sim {
namespace {

double WallSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// A single consumer thread that hands images to the dataset writer in the order queued.
class ImageWriterThread {
 public:
  explicit ImageWriterThread(io::AslDatasetWriter* writer)
      : writer_(writer), thread_([this] { Run(); }) {}
  ~ImageWriterThread() { static_cast<void>(Close()); }

  // Blocks while more than `kMaxQueued` images wait (bounded memory).
  void Push(size_t camera, core::TimeNs t_ns, cv::Mat image) {
    std::unique_lock<std::mutex> lock(mutex_);
    space_.wait(lock, [this] { return queue_.size() < kMaxQueued; });
    queue_.push_back({camera, t_ns, std::move(image)});
    ready_.notify_one();
  }
  // Waits for the queue to drain and returns the first error.
  core::Status Close() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      closed_ = true;
      ready_.notify_one();
    }
    if (thread_.joinable()) thread_.join();
    return status_;
  }

 private:
  struct Item {
    size_t camera;
    core::TimeNs t_ns;
    cv::Mat image;
  };
  static constexpr size_t kMaxQueued = 8;

  void Run() {
    while (true) {
      Item item;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        ready_.wait(lock, [this] { return closed_ || !queue_.empty(); });
        if (queue_.empty()) return;
        item = std::move(queue_.front());
        queue_.pop_front();
        space_.notify_one();
      }
      if (status_.ok()) status_ = writer_->AddImage(item.camera, item.t_ns, item.image);
    }
  }

  io::AslDatasetWriter* writer_;
  std::mutex mutex_;
  std::condition_variable ready_;
  std::condition_variable space_;
  std::deque<Item> queue_;
  bool closed_ = false;
  core::Status status_;
  std::thread thread_;
};

}  // namespace

core::Status SessionOptions::Validate() const {
  if (motion_blur_samples < 1)
    return core::InvalidArgument("session motion_blur_samples must be >= 1");
  if (!(exposure_time_s >= 0.0 && exposure_time_s < 0.05)) {
    return core::InvalidArgument("session exposure_time_s must be in [0, 0.05)");
  }
  if (!(shadow_texel_m > 0.005))
    return core::InvalidArgument("session shadow_texel_m must be > 5 mm");
  if (png_compression < 0 || png_compression > 9) {
    return core::InvalidArgument("session png_compression must be in [0, 9]");
  }
  return sensor.Validate();
}

io::Trajectory ToGroundTruthTrajectory(const std::vector<GroundTruthSample>& samples) {
  io::Trajectory t;
  t.source_format = io::TrajectoryFormat::kEuroc;
  t.poses.reserve(samples.size());
  for (const GroundTruthSample& s : samples) {
    io::StampedPose p;
    p.t_ns = s.t_ns;
    p.T_W_B = s.T_W_I;
    p.v_W = s.v_W;
    p.gyro_bias = s.gyro_bias;
    p.accel_bias = s.accel_bias;
    t.poses.push_back(p);
  }
  return t;
}

SessionRenderer::SessionRenderer(const World* world, sensors::Rig rig, const RenderOptions& options)
    : world_(world), rig_(std::move(rig)), renderer_(world, options) {
  for (const sensors::RigCamera& c : rig_.cameras) renderer_.AddCamera(c.camera);
}

std::vector<core::TimeNs> SessionRenderer::FrameTimes(core::TimeNs t0_ns, double duration_s) const {
  std::vector<core::TimeNs> times;
  const double period_s = 1.0 / rig_.cameras.front().rate_hz;
  for (int64_t k = 0;; ++k) {
    const core::TimeNs dt_ns = core::SecondsToNs(static_cast<double>(k) * period_s);
    if (core::NsToSeconds(dt_ns) > duration_s + 1e-9) break;
    times.push_back(t0_ns + dt_ns);
  }
  return times;
}

SunVisibility SessionRenderer::Shadows(const SessionInput& input,
                                       const SessionOptions& options) const {
  return SunVisibility::Compute(*world_, input.appearance.sun_direction_W, options.shadow_texel_m,
                                renderer_.options().num_threads);
}

std::vector<cv::Mat> SessionRenderer::RenderFrame(const SessionInput& input, core::TimeNs t_ns,
                                                  const SessionOptions& options,
                                                  const SunVisibility* shadows,
                                                  AutoExposure* exposure,
                                                  int64_t frame_index) const {
  // Kalibr's convention: t_imu = t_cam + time_offset; trajectory time runs on the IMU clock.
  const double t_s = core::NsToSeconds(t_ns + rig_.time_offset_ns - input.t0_ns);
  const int blur = options.motion_blur_samples;
  std::vector<RadianceImage> radiance(rig_.cameras.size());
  RadianceImage sub;
  for (int b = 0; b < blur; ++b) {
    const double t =
        blur == 1 ? t_s
                  : t_s + options.exposure_time_s * (static_cast<double>(b) / (blur - 1) - 0.5);
    const core::SE3 T_W_I =
        input.trajectory->Evaluate(std::clamp(t, 0.0, input.trajectory->duration_s())).T_W_I;
    for (size_t c = 0; c < rig_.cameras.size(); ++c) {
      renderer_.Render(static_cast<int>(c), T_W_I * rig_.cameras[c].T_I_C, input.appearance,
                       shadows, b == 0 ? &radiance[c] : &sub);
      if (b > 0) {
        for (size_t p = 0; p < sub.radiance.size(); ++p) radiance[c].radiance[p] += sub.radiance[p];
      }
    }
  }
  if (blur > 1) {
    for (RadianceImage& r : radiance) {
      for (float& v : r.radiance) v /= static_cast<float>(blur);
    }
  }
  const double e = options.sensor.auto_exposure ? exposure->Update(MeanRadiance(radiance[0]))
                                                : options.sensor.exposure;
  std::vector<cv::Mat> images;
  for (size_t c = 0; c < radiance.size(); ++c) {
    images.push_back(Develop(radiance[c], e, input.appearance, options.sensor,
                             Hash(input.noise_seed, static_cast<uint64_t>(frame_index), c),
                             renderer_.options().num_threads));
  }
  return images;
}

core::Expected<SessionSummary> SessionRenderer::Write(const std::string& root,
                                                      const SessionInput& input,
                                                      const SessionOptions& options,
                                                      core::ProgressReporter* progress) const {
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  LONGMAP_RETURN_IF_ERROR(input.appearance.Validate());
  LONGMAP_CHECK(input.trajectory != nullptr, "session without a trajectory");
  const double start = WallSeconds();
  io::AslDatasetWriterOptions writer_options;
  writer_options.png_compression = options.png_compression;
  LONGMAP_ASSIGN_OR_RETURN(io::AslDatasetWriter writer,
                           io::AslDatasetWriter::Create(root, rig_, writer_options));
  SessionSummary summary;
  for (const sensors::ImuSample& s : input.imu) LONGMAP_RETURN_IF_ERROR(writer.AddImu(s));
  summary.imu_samples = static_cast<int64_t>(input.imu.size());
  if (!input.ground_truth.poses.empty()) {
    LONGMAP_RETURN_IF_ERROR(writer.SetGroundTruth(input.ground_truth));
    for (size_t k = 1; k < input.ground_truth.poses.size(); ++k) {
      summary.distance_m +=
          (input.ground_truth.poses[k].T_W_B.t() - input.ground_truth.poses[k - 1].T_W_B.t())
              .norm();
    }
  }

  const SunVisibility shadows = Shadows(input, options);
  AutoExposure exposure(options.sensor);
  const std::vector<core::TimeNs> times = FrameTimes(input.t0_ns, input.trajectory->duration_s());
  double render_s = 0.0;
  {
    ImageWriterThread image_writer(&writer);
    for (size_t k = 0; k < times.size(); ++k) {
      const double t_render = WallSeconds();
      std::vector<cv::Mat> images =
          RenderFrame(input, times[k], options, &shadows, &exposure, static_cast<int64_t>(k));
      render_s += WallSeconds() - t_render;
      for (size_t c = 0; c < images.size(); ++c)
        image_writer.Push(c, times[k], std::move(images[c]));
      if (progress != nullptr) progress->Add(static_cast<int64_t>(images.size()));
    }
    LONGMAP_RETURN_IF_ERROR(image_writer.Close());
  }
  LONGMAP_RETURN_IF_ERROR(writer.Finish());
  summary.frames = static_cast<int64_t>(times.size());
  summary.images = summary.frames * static_cast<int64_t>(rig_.cameras.size());
  summary.seconds = WallSeconds() - start;
  summary.render_ms_per_image =
      summary.images > 0 ? 1e3 * render_s / static_cast<double>(summary.images) : 0.0;
  return summary;
}

}  // namespace longmap::sim
