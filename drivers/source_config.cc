#include "drivers/source_config.h"

#include <cstdio>
#include <filesystem>
#include <utility>

#include "drivers/replay/asl_replay_data.h"
#include "drivers/usb_imu/libusb_backend.h"
#include "drivers/usb_imu/zr300_imu_source.h"
#include "drivers/v4l2/v4l2_source.h"
#include "shared/core/yaml_options.h"
#include "shared/io/calibration.h"

namespace longmap::drivers {
namespace {

namespace fs = std::filesystem;

std::string Resolve(const std::string& config_path, const std::string& path) {
  if (path.empty() || fs::path(path).is_absolute()) return path;
  return (fs::path(config_path).parent_path() / path).lexically_normal().string();
}

// "8086:0ad0" -> (0x8086, 0x0ad0).
bool ParseUsbId(const std::string& text, uint16_t* vendor_id, uint16_t* product_id) {
  unsigned vendor = 0, product = 0;
  char tail = 0;
  if (text.size() != 9 || text[4] != ':' ||
      std::sscanf(text.c_str(), "%4x:%4x%c", &vendor, &product, &tail) != 2) {
    return false;
  }
  *vendor_id = static_cast<uint16_t>(vendor);
  *product_id = static_cast<uint16_t>(product);
  return vendor != 0;
}

void ReadCamera(const YAML::Node& node, const std::string& source, const std::string& key_path,
                SourceConfig* config, core::Status* status) {
  core::YamlOptionsReader reader(node, source);
  v4l2::V4l2CameraOptions camera;
  std::string usb_id, exposure_control = "v4l2";
  double fps = 0.0;
  reader.ReadRequired("label", &camera.label);
  reader.Read("usb_id", &usb_id);
  reader.Read("device", &camera.identity.device_path);
  reader.Read("port", &camera.identity.usb_port_path);
  reader.Read("serial", &camera.identity.usb_serial);
  reader.Read("interface", &camera.identity.usb_interface);
  reader.Read("width", &camera.width);
  reader.Read("height", &camera.height);
  reader.Read("fps", &fps);
  reader.Read("num_buffers", &camera.num_buffers);
  reader.Read("exposure_control", &exposure_control);
  reader.Read("exposure", &camera.exposure);
  reader.Read("gain", &camera.gain);
  if (!usb_id.empty() &&
      !ParseUsbId(usb_id, &camera.identity.usb_vendor_id, &camera.identity.usb_product_id)) {
    reader.Fail("usb_id",
                "must be vendor:product in hex, like \"8086:0ad0\", got '" + usb_id + "'");
  }
  if (usb_id.empty() == camera.identity.device_path.empty()) {
    reader.Fail("usb_id", "or 'device' is needed, exactly one of them (in " + key_path + ")");
  }
  if (exposure_control == "v4l2") {
    camera.exposure_control = v4l2::ExposureControl::kV4l2;
  } else if (exposure_control == "zr300_xu") {
    camera.exposure_control = v4l2::ExposureControl::kZr300FisheyeXu;
  } else {
    reader.Fail("exposure_control", "must be v4l2 or zr300_xu, got '" + exposure_control + "'");
  }
  camera.fps = fps;  // 0: the rig's rate, filled in below
  if (status->ok()) *status = reader.Finish();
  if (!reader.Has("width")) camera.width = 0;  // the rig's size, filled in below
  if (!reader.Has("height")) camera.height = 0;
  config->cameras.push_back(std::move(camera));
}

void ReadSim(core::YamlOptionsReader& reader, sim::CitySimOptions* options) {
  longmap::sim::CityDatasetOptions& d = options->dataset;
  int64_t seed = static_cast<int64_t>(d.seed);
  std::string route = "own";
  reader.Read("seed", &seed);
  reader.Read("sessions", &d.sessions);
  reader.Read("session", &options->session);
  reader.Read("duration_s", &d.duration_s);
  reader.Read("stereo", &d.stereo);
  reader.Read("route", &route);
  reader.Read("appearance_change", &d.appearance_change);
  reader.Read("threads", &d.render.num_threads);
  if (seed < 0) reader.Fail("seed", "must be >= 0, got " + std::to_string(seed));
  d.seed = static_cast<uint64_t>(seed);
  const core::Expected<longmap::sim::RouteMode> mode = longmap::sim::RouteModeFromName(route);
  if (mode.ok()) {
    d.route = *mode;
  } else {
    reader.Fail("route", "must be own or shared, got '" + route + "'");
  }
  if (d.render.num_threads < 1) {
    reader.Fail("threads", "must be >= 1, got " + std::to_string(d.render.num_threads));
  }
  d.city.num_threads = d.render.num_threads;  // as `longmap sim city --threads`
}

}  // namespace

const char* SourceTypeName(SourceType type) {
  switch (type) {
    case SourceType::kAsl:
      return "asl";
    case SourceType::kRosbag:
      return "rosbag";
    case SourceType::kLive:
      return "live";
    case SourceType::kSim:
      return "sim";
  }
  return "unknown";
}

core::Expected<SourceConfig> ReadSourceConfig(const std::string& path) {
  LONGMAP_ASSIGN_OR_RETURN(const YAML::Node root, core::LoadYamlFile(path));
  core::YamlOptionsReader reader(root, path);
  SourceConfig config;
  config.config_path = path;
  std::string type;
  reader.ReadRequired("source", &type);
  if (type == "asl") {
    config.type = SourceType::kAsl;
  } else if (type == "rosbag") {
    config.type = SourceType::kRosbag;
  } else if (type == "live") {
    config.type = SourceType::kLive;
  } else if (type == "sim") {
    config.type = SourceType::kSim;
  } else if (reader.Has("source")) {
    reader.Fail("source", "must be asl, rosbag, live or sim, got '" + type + "'");
  }
  core::Status cameras_status;
  if (config.type == SourceType::kAsl || config.type == SourceType::kRosbag ||
      config.type == SourceType::kSim) {
    core::YamlOptionsReader& replay = reader.Child("replay");
    replay.Read("rate", &config.replay.rate);
    replay.Read("restamp_to_host", &config.replay.restamp_to_host);
    replay.Read("prefetch_frames", &config.replay.prefetch_frames);
    if (config.type != SourceType::kSim) replay.Read("loops", &config.replay.loops);
  }
  if (config.type == SourceType::kAsl) {
    reader.Child("asl").ReadRequired("path", &config.path);
  } else if (config.type == SourceType::kRosbag) {
    core::YamlOptionsReader& bag = reader.Child("rosbag");
    bag.ReadRequired("path", &config.path);
    bag.ReadRequired("calibration", &config.calibration);
    bag.Read("calibration_imu", &config.calibration_imu);
    bag.Read("image_topics", &config.topics.image_topics);
    bag.Read("imu_topic", &config.topics.imu_topic);
  } else if (config.type == SourceType::kSim) {
    ReadSim(reader.Child("sim"), &config.sim);
  } else {
    core::YamlOptionsReader& live = reader.Child("live");
    live.ReadRequired("calibration", &config.calibration);
    live.Read("calibration_imu", &config.calibration_imu);
    if (!live.Has("cameras")) {
      live.Fail("cameras", "is required but missing");
    } else {
      const YAML::Node cameras = live.Raw("cameras");
      if (!cameras.IsSequence() || cameras.size() == 0) {
        live.Fail("cameras", "must be a non-empty list of cameras");
      } else {
        for (size_t i = 0; i < cameras.size(); ++i) {
          ReadCamera(cameras[i], path, "live.cameras[" + std::to_string(i) + "]", &config,
                     &cameras_status);
        }
      }
    }
    core::YamlOptionsReader& imu = live.Child("imu");
    std::string imu_type = "zr300";
    imu.Read("type", &imu_type);
    imu.Read("port", &config.imu.port_path);
    if (imu_type == "zr300") {
      config.zr300_imu = true;
    } else if (imu_type != "none") {
      imu.Fail("type", "must be zr300 or none, got '" + imu_type + "'");
    }
  }
  LONGMAP_RETURN_IF_ERROR(reader.Finish());
  LONGMAP_RETURN_IF_ERROR(cameras_status);
  LONGMAP_RETURN_IF_ERROR(config.replay.Validate().WithContext(path));
  LONGMAP_RETURN_IF_ERROR(config.topics.Validate().WithContext(path));
  if (config.type == SourceType::kSim) {
    LONGMAP_RETURN_IF_ERROR(config.sim.Validate().WithContext(path));
  }
  config.path = Resolve(path, config.path);
  config.calibration = Resolve(path, config.calibration);
  config.calibration_imu = Resolve(path, config.calibration_imu);
  return config;
}

namespace {

class ReplayOpenedSource final : public OpenedSource {
 public:
  ReplayOpenedSource(std::unique_ptr<replay::ReplaySource> source, std::string description)
      : source_(std::move(source)), description_(std::move(description)) {}
  SensorSource& source() override { return *source_; }
  const sensors::Rig& rig() const override { return source_->data().rig(); }
  replay::ReplaySource* replay() override { return source_.get(); }
  bool finished() const override { return source_->finished(); }
  std::optional<core::TimeNs> SourceTimeNs(core::TimeNs stamp_ns) const override {
    return source_->RecordingTimeNs(stamp_ns);
  }
  bool paced_by_sink() const override { return source_->options().rate == 0.0; }
  std::string Describe() const override { return description_; }

 private:
  std::unique_ptr<replay::ReplaySource> source_;
  std::string description_;
};

// V4L2 cameras plus, optionally, the ZR300 motion module, as one source. Members are declared so
// that the sources go before the system seams they use.
class LiveSource final : public OpenedSource, public SensorSource {
 public:
  LiveSource(sensors::Rig rig, std::string description)
      : rig_(std::move(rig)), description_(std::move(description)) {}
  ~LiveSource() override { Stop(); }

  SensorSource& source() override { return *this; }
  const sensors::Rig& rig() const override { return rig_; }
  replay::ReplaySource* replay() override { return nullptr; }
  std::string Describe() const override { return description_; }

  core::Status Start(SensorSink* sink) override {
    LONGMAP_RETURN_IF_ERROR(cameras_->Start(sink));
    if (imu_ != nullptr) {
      const core::Status status = imu_->Start(sink);
      if (!status.ok()) {
        cameras_->Stop();
        return status;
      }
    }
    return {};
  }
  void Stop() override {
    if (imu_ != nullptr) imu_->Stop();
    if (cameras_ != nullptr) cameras_->Stop();
  }
  void Reconnect() override {
    cameras_->Reconnect();
    if (imu_ != nullptr) imu_->Reconnect();
  }
  std::vector<StreamStatus> Status() const override {
    std::vector<StreamStatus> out = cameras_->Status();
    if (imu_ != nullptr) {
      for (StreamStatus& s : imu_->Status()) out.push_back(std::move(s));
    }
    return out;
  }

  sensors::Rig rig_;
  std::string description_;
  v4l2::LinuxV4l2Syscalls syscalls_;
  std::unique_ptr<usb_imu::LibusbBackend> usb_;
  std::unique_ptr<v4l2::V4l2CameraSource> cameras_;
  std::unique_ptr<usb_imu::Zr300ImuSource> imu_;
};

core::Expected<std::unique_ptr<OpenedSource>> OpenLive(const SourceConfig& config) {
  LONGMAP_ASSIGN_OR_RETURN(sensors::Rig rig,
                           io::ReadRigCalibration(config.calibration, config.calibration_imu));
  std::vector<v4l2::V4l2CameraOptions> cameras = config.cameras;
  std::vector<bool> used(rig.cameras.size(), false);
  std::string description = "live:";
  for (v4l2::V4l2CameraOptions& camera : cameras) {
    const int index = rig.CameraIndex(camera.label);
    if (index < 0) {
      return core::InvalidArgument(config.config_path + ": live camera '" + camera.label +
                                   "' is not in the calibration " + config.calibration);
    }
    if (used[index]) {
      return core::InvalidArgument(config.config_path + ": live camera '" + camera.label +
                                   "' is listed twice");
    }
    used[index] = true;
    const sensors::RigCamera& calibrated = rig.cameras[index];
    camera.camera_index = index;
    if (camera.width == 0) camera.width = calibrated.camera.width();
    if (camera.height == 0) camera.height = calibrated.camera.height();
    if (camera.fps == 0.0) camera.fps = calibrated.rate_hz;
    if (camera.width != calibrated.camera.width() || camera.height != calibrated.camera.height()) {
      return core::InvalidArgument(config.config_path + ": live camera '" + camera.label +
                                   "' asks for " + std::to_string(camera.width) + "x" +
                                   std::to_string(camera.height) + " but its calibration is for " +
                                   std::to_string(calibrated.camera.width()) + "x" +
                                   std::to_string(calibrated.camera.height()));
    }
    LONGMAP_RETURN_IF_ERROR(camera.Validate().WithContext(config.config_path));
    description += " " + camera.label + " " + camera.identity.ToString();
  }
  for (size_t i = 0; i < used.size(); ++i) {
    if (!used[i]) {
      return core::InvalidArgument(config.config_path + ": calibration camera '" +
                                   rig.cameras[i].label + "' has no live camera entry");
    }
  }
  auto live = std::make_unique<LiveSource>(rig, std::string());
  live->cameras_ = std::make_unique<v4l2::V4l2CameraSource>(
      cameras, v4l2::V4l2Environment{&live->syscalls_, &core::MonotonicClock::Instance()});
  if (config.zr300_imu) {
    LONGMAP_RETURN_IF_ERROR(config.imu.Validate().WithContext(config.config_path));
    LONGMAP_ASSIGN_OR_RETURN(live->usb_, usb_imu::LibusbBackend::Create());
    live->imu_ = std::make_unique<usb_imu::Zr300ImuSource>(
        config.imu,
        usb_imu::MotionModuleEnvironment{live->usb_.get(), &core::MonotonicClock::Instance(), {}});
    description += " + zr300 motion module";
  }
  live->description_ = description;
  return std::unique_ptr<OpenedSource>(std::move(live));
}

class SimOpenedSource final : public OpenedSource {
 public:
  SimOpenedSource(std::unique_ptr<sim::SimSource> source, std::string description)
      : source_(std::move(source)), description_(std::move(description)) {}
  SensorSource& source() override { return *source_; }
  const sensors::Rig& rig() const override { return source_->frames().rig(); }
  replay::ReplaySource* replay() override { return nullptr; }
  sim::SimSource* sim() override { return source_.get(); }
  bool finished() const override { return source_->finished(); }
  std::optional<core::TimeNs> SourceTimeNs(core::TimeNs stamp_ns) const override {
    return source_->SessionTimeNs(stamp_ns);
  }
  bool paced_by_sink() const override { return source_->options().rate == 0.0; }
  std::string Describe() const override { return description_; }

 private:
  std::unique_ptr<sim::SimSource> source_;
  std::string description_;
};

std::string RateText(double rate) {
  char text[32];
  std::snprintf(text, sizeof(text), "%g", rate);
  return text;
}

core::Expected<std::unique_ptr<OpenedSource>> OpenSim(const SourceConfig& config,
                                                      replay::ReplayClock* clock) {
  core::Expected<std::unique_ptr<sim::CitySimFrames>> frames =
      sim::CitySimFrames::Create(config.sim);
  if (!frames.ok()) return frames.status().WithContext(config.config_path);
  sim::SimSourceOptions options;
  options.rate = config.replay.rate;
  options.restamp_to_host = config.replay.restamp_to_host;
  options.render_ahead_frames = config.replay.prefetch_frames;
  const std::string description = (*frames)->Describe() + " at rate " + RateText(options.rate);
  core::Expected<std::unique_ptr<sim::SimSource>> source =
      sim::SimSource::Create(std::move(*frames), options, clock);
  if (!source.ok()) return source.status().WithContext(config.config_path);
  return std::unique_ptr<OpenedSource>(
      new SimOpenedSource(std::move(source).value(), description));
}

}  // namespace

core::Expected<std::unique_ptr<OpenedSource>> OpenSource(const SourceConfig& config,
                                                         replay::ReplayClock* clock) {
  if (config.type == SourceType::kLive) return OpenLive(config);
  if (config.type == SourceType::kSim) return OpenSim(config, clock);
  std::unique_ptr<replay::ReplayData> data;
  if (config.type == SourceType::kAsl) {
    LONGMAP_ASSIGN_OR_RETURN(data, replay::AslReplayData::Open(config.path));
  } else {
    LONGMAP_ASSIGN_OR_RETURN(sensors::Rig rig,
                             io::ReadRigCalibration(config.calibration, config.calibration_imu));
    LONGMAP_ASSIGN_OR_RETURN(data,
                             replay::RosbagReplayData::Open(config.path, config.topics, std::move(rig)));
  }
  const std::string description = data->Describe() + " at rate " + RateText(config.replay.rate);
  core::Expected<std::unique_ptr<replay::ReplaySource>> source =
      replay::ReplaySource::Create(std::move(data), config.replay, clock);
  if (!source.ok()) return source.status().WithContext(config.config_path);
  return std::unique_ptr<OpenedSource>(
      new ReplayOpenedSource(std::move(source).value(), description));
}

}  // namespace longmap::drivers
