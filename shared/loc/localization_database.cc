#include "shared/loc/localization_database.h"

#include <string>

namespace longmap::loc {

core::Status LocalizationDatabase::Validate() const {
  const size_t n = descriptors.size();
  if (landmark_of.size() != n || keyframe_of.size() != n) {
    return core::InvalidArgument("localization database: " + std::to_string(n) +
                                 " descriptors, " + std::to_string(landmark_of.size()) +
                                 " landmark indices, " + std::to_string(keyframe_of.size()) +
                                 " keyframe indices: expected equal counts");
  }
  if (n > 0xFFFFFFFFull) {
    return core::InvalidArgument("localization database: more than 2^32 observations");
  }
  for (size_t i = 0; i < n; ++i) {
    if (landmark_of[i] >= p_G_landmarks.size()) {
      return core::InvalidArgument("localization database: observation " + std::to_string(i) +
                                   ": landmark index " + std::to_string(landmark_of[i]) +
                                   " >= " + std::to_string(p_G_landmarks.size()) + " landmarks");
    }
    if (keyframe_of[i] >= num_keyframes) {
      return core::InvalidArgument("localization database: observation " + std::to_string(i) +
                                   ": keyframe index " + std::to_string(keyframe_of[i]) +
                                   " >= num_keyframes " + std::to_string(num_keyframes));
    }
  }
  for (size_t l = 0; l < p_G_landmarks.size(); ++l) {
    if (!p_G_landmarks[l].allFinite()) {
      return core::InvalidArgument("localization database: landmark " + std::to_string(l) +
                                   ": non-finite position");
    }
  }
  return core::Status::Ok();
}

int AutoNumNeighbors(size_t n) {
  if (n < 10'000) return 1;
  if (n < 100'000) return 2;
  if (n < 1'000'000) return 3;
  if (n < 10'000'000) return 6;
  return 8;
}

}  // namespace longmap::loc
