#include "drivers/replay/asl_replay_data.h"

namespace longmap::drivers::replay {

core::Expected<std::unique_ptr<AslReplayData>> AslReplayData::Open(const std::string& root) {
  LONGMAP_ASSIGN_OR_RETURN(io::AslDataset dataset, io::AslDataset::Open(root));
  return std::unique_ptr<AslReplayData>(new AslReplayData(root, std::move(dataset)));
}

size_t AslReplayData::num_frames(size_t camera_index) const {
  return dataset_.frames(camera_index).size();
}

core::Expected<ReplayImage> AslReplayData::LoadFrame(size_t camera_index, size_t frame_index) {
  LONGMAP_ASSIGN_OR_RETURN(cv::Mat gray, dataset_.LoadImage(camera_index, frame_index));
  return ReplayImage{dataset_.frames(camera_index)[frame_index].t_ns, std::move(gray)};
}

}  // namespace longmap::drivers::replay
