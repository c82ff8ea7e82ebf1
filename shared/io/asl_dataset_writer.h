#pragma once

// Writes an ASL / EuRoC dataset folder (layout in asl_dataset.h) from streamed images and IMU
// samples: the simulator produces thousands of frames, so nothing but the csv lines is held in
// memory. The dataset is built in "<root>.tmp-<pid>" and appears at `root` only when Finish()
// succeeds; an existing dataset at `root` is swapped out atomically (renameat2 RENAME_EXCHANGE)
// only then. A writer destroyed without Finish() removes its temporary folder and leaves `root`
// as it was. Output is deterministic: the same calls give byte-identical files.
//
//   LONGMAP_ASSIGN_OR_RETURN(io::AslDatasetWriter writer, io::AslDatasetWriter::Create(root, rig));
//   LONGMAP_RETURN_IF_ERROR(writer.AddImu(sample));
//   LONGMAP_RETURN_IF_ERROR(writer.AddImage(0, t_ns, image));
//   LONGMAP_RETURN_IF_ERROR(writer.Finish());

#include <cstddef>
#include <memory>
#include <string>

#include <opencv2/core.hpp>

#include "shared/core/status.h"
#include "shared/core/time.h"
#include "shared/io/trajectory.h"
#include "shared/sensors/imu.h"
#include "shared/sensors/rig.h"

namespace longmap::io {

struct AslDatasetWriterOptions {
  // zlib level 0 (none) .. 9 (smallest), fixed per dataset so output is byte-identical. Level 1
  // encodes a 752x480 grey frame ~35% faster than 3 for ~8% more bytes, and the simulator writes
  // thousands of frames.
  int png_compression = 1;

  core::Status Validate() const;
};

class AslDatasetWriter {
 public:
  // Validates the rig and starts the temporary folder. `root` (the folder that will hold mav0/)
  // must not exist, or be an empty folder, or hold an ASL dataset (a mav0/ folder): anything else
  // is refused rather than replaced. Cameras are written as cam0, cam1, ... in rig order.
  static core::Expected<AslDatasetWriter> Create(const std::string& root, const sensors::Rig& rig,
                                                 const AslDatasetWriterOptions& options = {});
  AslDatasetWriter(AslDatasetWriter&&) noexcept;
  AslDatasetWriter& operator=(AslDatasetWriter&&) = delete;
  ~AslDatasetWriter();

  // Writes camN/data/<t_ns>.png. The image must have the calibrated size and be 8- or 16-bit
  // with 1, 3 or 4 channels; t_ns must increase per camera.
  core::Status AddImage(size_t camera_index, core::TimeNs t_ns, const cv::Mat& image);
  // Appends to imu0/data.csv; t_ns must increase.
  core::Status AddImu(const sensors::ImuSample& sample);
  // Ground truth for state_groundtruth_estimate0/data.csv (EuRoC format), written on Finish().
  // Timestamps must increase.
  core::Status SetGroundTruth(const Trajectory& ground_truth);

  // Commits the csv and yaml files, makes the images durable and moves the folder to `root`.
  core::Status Finish();

  const std::string& root() const;
  const std::string& temp_root() const;
  size_t num_images() const;
  size_t num_imu_samples() const;

 private:
  struct State;
  explicit AslDatasetWriter(std::unique_ptr<State> state);

  std::unique_ptr<State> state_;
};

}  // namespace longmap::io
