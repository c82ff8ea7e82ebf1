#include "shared/features/feature_options_io.h"

namespace longmap::features {

void ReadBriskDescriberOptions(core::YamlOptionsReader* reader, BriskDescriberOptions* options) {
  // yaml-cpp reads floats as double; narrowing here keeps the reader's type list short.
  double pattern_scale = options->pattern_scale;
  double keypoint_size_px = options->keypoint_size_px;
  reader->Read("pattern_scale", &pattern_scale);
  reader->Read("keypoint_size_px", &keypoint_size_px);
  options->pattern_scale = static_cast<float>(pattern_scale);
  options->keypoint_size_px = static_cast<float>(keypoint_size_px);
}

}  // namespace longmap::features
