#pragma once

// The drivers' source factory: a source config (which source, where its data or devices are, and
// the rig calibration) in, an opened SensorSource out. It sits at drivers/ itself, above its
// backends (replay/, sim/, v4l2/, usb_imu/), the one place that knows all of them: longmapd's
// `source:`, `longmap record` and anything else that needs "a source named by a yaml file" go
// through it. Keys are strict (core::YamlOptionsReader): an unknown or ill-typed key is an error
// naming file, line and key. Relative paths are relative to the config file's folder.
//
//   source: asl                 # asl | rosbag | live | sim
//   replay:                     # asl, rosbag and sim
//     rate: 1.0                 #   speed factor; 0 = as fast as the consumer takes it
//     restamp_to_host: true     #   stamps on the host clock, else the recording's times
//     prefetch_frames: 4        #   images loaded ahead per camera (sim: rendered ahead)
//     loops: 1                  #   asl and rosbag: plays the recording this many times, time
//                               #   shifted to keep increasing (replay_source.h)
//   asl:
//     path: MH_01_easy          #   the folder holding mav0/ (its calibration is used)
//   rosbag:
//     path: MH_01_easy.bag
//     calibration: ../config/sensors/euroc.yaml   # a bag has none
//     calibration_imu: ""       #   the IMU file, for two-file formats (Kalibr, maplab)
//     image_topics: [/cam0/image_raw, /cam1/image_raw]   # camera i = topic i
//     imu_topic: /imu0
//   live:
//     calibration: ../config/sensors/zr300.yaml
//     calibration_imu: ""
//     cameras:                  # one per rig camera, matched by label
//       - label: cam0
//         usb_id: "8086:0ad0"   #   vendor:product; or device: /dev/video0 for a non-USB camera
//         port: ""              #   USB port path "2-1.3"; "" = any
//         serial: ""
//         interface: -1         #   bInterfaceNumber; -1 = any
//         fps: 30               #   default: the rig's rate_hz
//         num_buffers: 4
//         exposure_control: zr300_xu   # v4l2 | zr300_xu
//         exposure: -1          #   device units; -1 keeps the device's setting
//         gain: -1
//     imu:
//       type: zr300             #   zr300 | none
//       port: ""                #   USB port path of the 0ad0 device; "" = the first found
//   sim:                        # session k of `longmap sim city`, rendered live (drivers/sim);
//     seed: 1                   #   the same keys give the frames and IMU samples that
//     sessions: 4               #   `longmap sim city --seed 1 --sessions 4 ...` writes to
//     session: 0                #   session_0k (sessions only sets the appearance change,
//     duration_s: 60            #   appearance_change * session / (sessions - 1))
//     stereo: true              #   false: cam0 only
//     route: own                #   own | shared
//     appearance_change: 0.0    #   change of the last session, in [0, 1]
//     threads: 2                #   render (and texture) threads
//   The rig is the simulator's own (sim::DefaultSimRig = config/sensors/sim.yaml). At rate > 0 a
//   frame the renderer has not finished by its deadline is dropped like a camera drops one: the
//   default stereo rig renders about 3 frames/s with 2 threads on a loaded 2-core machine, so
//   rate 1 delivered 16 of 101 frames (and all 1001 IMU samples) of a 5 s session there; rate 0
//   delivers every frame (drivers/sim/sim_source.h).
//
// Calibration files: anything io::ReadRigCalibration reads, e.g. the whole-rig EuRoC files of
// config/sensors/ (shared/io/euroc_rig_file.h).

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "drivers/replay/replay_source.h"
#include "drivers/replay/rosbag_replay_data.h"
#include "drivers/sensor_source.h"
#include "drivers/sim/sim_frames.h"
#include "drivers/sim/sim_source.h"
#include "drivers/usb_imu/motion_module_reader.h"
#include "drivers/v4l2/v4l2_camera.h"
#include "shared/core/status.h"
#include "shared/sensors/rig.h"

namespace longmap::drivers {

enum class SourceType { kAsl, kRosbag, kLive, kSim };
const char* SourceTypeName(SourceType type);  // "asl", "rosbag", "live", "sim"

struct SourceConfig {
  std::string config_path;  // the file it was read from, for messages
  SourceType type = SourceType::kAsl;
  replay::ReplayOptions replay;
  std::string path;  // asl folder or bag file
  replay::RosbagTopics topics;
  std::string calibration;                       // rosbag and live
  std::string calibration_imu;                   // optional second file
  std::vector<v4l2::V4l2CameraOptions> cameras;  // live; camera_index from the rig label
  bool zr300_imu = false;                        // live
  usb_imu::MotionModuleOptions imu;              // live
  sim::CitySimOptions sim;                       // sim (replay: its pacing)
};

core::Expected<SourceConfig> ReadSourceConfig(const std::string& path);

// A source built from a config, with whatever it needs kept alive alongside it.
class OpenedSource {
 public:
  virtual ~OpenedSource() = default;
  virtual SensorSource& source() = 0;
  virtual const sensors::Rig& rig() const = 0;
  // The replay source, or null for live devices and the simulator.
  virtual replay::ReplaySource* replay() = 0;
  // The simulator source, or null.
  virtual sim::SimSource* sim() { return nullptr; }
  // A source that ends by itself (replay, sim): true once it has delivered everything. Live
  // devices never finish.
  virtual bool finished() const { return false; }
  // The source's own time (recording or session: the clock of its ground truth) of a delivered
  // stamp; nullopt for live devices and before the first delivery.
  virtual std::optional<core::TimeNs> SourceTimeNs(core::TimeNs /*stamp_ns*/) const {
    return std::nullopt;
  }
  // True if the source waits for its sink (replay or sim at rate 0): the sink may block and so
  // pace it losslessly. Live devices and paced sources must never be held up.
  virtual bool paced_by_sink() const { return false; }
  // A one-line description: "ASL folder /data/MH_01 at rate 0", "live: cam0 8086:0ad0 + zr300".
  virtual std::string Describe() const = 0;
};

// Opens the data (replay) or prepares the devices (live: they are opened on Start, and an absent
// device is not an error, see SensorSource::Start). `clock` is for replay pacing (null: the host's
// CLOCK_MONOTONIC).
core::Expected<std::unique_ptr<OpenedSource>> OpenSource(const SourceConfig& config,
                                                         replay::ReplayClock* clock = nullptr);

}  // namespace longmap::drivers
