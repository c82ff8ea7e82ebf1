#pragma once

// What a FrameLocalizer needs from a map, with the owner that keeps it alive: a loaded
// LocalizationMap in longmapd and `longmap localize`, a synthetic index in tests. Runtime only:
// nothing here is for evaluation (a map's ground truth stays in the LocalizationMap, for the
// tools that score after the fact).

#include <memory>
#include <span>
#include <string>

#include <Eigen/Core>

#include "shared/core/status.h"
#include "shared/loc/inverted_multi_index.h"
#include "shared/loc/localization_map.h"

namespace longmap::loc {

struct LocalizationMapHandle {
  std::shared_ptr<const void> owner;
  const InvertedMultiIndex* index = nullptr;
  std::span<const Eigen::Vector3d> p_G_landmarks;
  std::string description;  // "map.loc: 12000 landmarks, 180000 observations, 300 keyframes"
};

// A handle onto a map already loaded; `name` starts the description (the file, in messages).
LocalizationMapHandle MakeLocalizationMapHandle(std::shared_ptr<const LocalizationMap> map,
                                                const std::string& name);

// LoadLocalizationMap (memory-mapped, every section checked) into a handle. longmapd calls it
// at start and on SIGHUP.
core::Expected<LocalizationMapHandle> LoadLocalizationMapHandle(const std::string& path);

}  // namespace longmap::loc
