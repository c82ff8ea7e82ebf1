#pragma once

// ReplayData over an ASL / EuRoC folder (io::AslDataset: csv and yaml parsed at Open, images
// decoded only in LoadFrame).

#include <memory>
#include <string>

#include "drivers/replay/replay_data.h"
#include "shared/io/asl_dataset.h"

namespace longmap::drivers::replay {

class AslReplayData final : public ReplayData {
 public:
  // `root` holds mav0/ (or is mav0/); errors are AslDataset::Open's ("file:line: ...").
  static core::Expected<std::unique_ptr<AslReplayData>> Open(const std::string& root);

  std::string Describe() const override { return "ASL folder " + root_; }
  const sensors::Rig& rig() const override { return dataset_.rig(); }
  const std::vector<sensors::ImuSample>& imu() const override { return dataset_.imu(); }
  size_t num_cameras() const override { return dataset_.num_cameras(); }
  size_t num_frames(size_t camera_index) const override;
  core::Expected<ReplayImage> LoadFrame(size_t camera_index, size_t frame_index) override;

  const io::AslDataset& dataset() const { return dataset_; }

 private:
  AslReplayData(std::string root, io::AslDataset dataset)
      : root_(std::move(root)), dataset_(std::move(dataset)) {}

  std::string root_;
  io::AslDataset dataset_;
};

}  // namespace longmap::drivers::replay
