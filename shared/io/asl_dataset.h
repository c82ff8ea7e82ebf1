#pragma once

// The EuRoC / ASL dataset folder, read side (asl_dataset_writer.h writes it):
//
//   ROOT/mav0/cam0/data.csv        "#timestamp [ns],filename" then "t,t.png" a line
//   ROOT/mav0/cam0/data/<t>.png
//   ROOT/mav0/cam0/sensor.yaml     (euroc_calibration.h)
//   ROOT/mav0/cam1/...             optional, likewise (cam2, ... too)
//   ROOT/mav0/imu0/data.csv        "#timestamp [ns],w_RS_S_x [rad s^-1],...,a_RS_S_z [m s^-2]"
//   ROOT/mav0/imu0/sensor.yaml
//   ROOT/mav0/state_groundtruth_estimate0/data.csv   optional (trajectory.h, EuRoC format)
//
// Open() parses every csv and yaml eagerly and rejects the dataset with "file:line: ..." on the
// first malformed line; timestamps must strictly increase within each file. Images are decoded
// only when asked for (a sequence is gigabytes of PNG).

#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "shared/core/status.h"
#include "shared/core/time.h"
#include "shared/io/trajectory.h"
#include "shared/sensors/imu.h"
#include "shared/sensors/rig.h"

namespace longmap::io {

struct AslFrame {
  core::TimeNs t_ns = 0;
  std::string filename;  // relative to camN/data/, as listed in data.csv
};

// Frames of two cameras matched by timestamp (EuRoC's cameras are hardware-triggered together).
struct StereoPairing {
  std::vector<std::pair<size_t, size_t>> pairs;  // (frame index in first, in second)
  size_t unpaired_first = 0;
  size_t unpaired_second = 0;
  bool all_paired() const { return unpaired_first == 0 && unpaired_second == 0; }
};

// The csv files of the format, usable on their own (the replay driver streams them).
core::Expected<std::vector<AslFrame>> ReadAslCameraCsv(const std::string& path);
core::Expected<std::vector<sensors::ImuSample>> ReadAslImuCsv(const std::string& path);

// Decodes an image as 8-bit grey: 16-bit images keep their high byte (value / 256), colour
// (BGR or BGRA) is converted with OpenCV's luma weights. Errors name the file.
core::Expected<cv::Mat> LoadGrayImage(const std::string& path);

class AslDataset {
 public:
  // `root` is the folder that holds mav0/, or mav0/ itself.
  static core::Expected<AslDataset> Open(const std::string& root);

  const std::string& mav0_dir() const { return mav0_dir_; }
  // Cameras labelled cam0, cam1, ... in folder order, IMU imu0 (euroc_calibration.h).
  const sensors::Rig& rig() const { return rig_; }
  size_t num_cameras() const { return frames_.size(); }
  const std::vector<AslFrame>& frames(size_t camera_index) const;
  const std::vector<sensors::ImuSample>& imu() const { return imu_; }
  const std::optional<Trajectory>& ground_truth() const { return ground_truth_; }

  std::string ImagePath(size_t camera_index, size_t frame_index) const;
  // LoadGrayImage of the frame; the error also says which camera and frame it was.
  core::Expected<cv::Mat> LoadImage(size_t camera_index, size_t frame_index) const;

  // Matches frames of two cameras whose timestamps differ by at most max_offset_ns.
  StereoPairing PairFrames(size_t first_camera = 0, size_t second_camera = 1,
                           core::TimeNs max_offset_ns = 0) const;
  // True for two or more cameras whose cam0 and cam1 timestamps are identical, frame for frame.
  bool stereo_synchronized() const;

 private:
  AslDataset() = default;

  std::string mav0_dir_;
  sensors::Rig rig_;
  std::vector<std::vector<AslFrame>> frames_;  // per camera
  std::vector<sensors::ImuSample> imu_;
  std::optional<Trajectory> ground_truth_;
};

}  // namespace longmap::io
