#include "daemon/map_loader.h"

#include <memory>

#include "shared/loc/localization_map.h"

namespace longmap::daemon {

core::Expected<LocalizationMapHandle> LoadMapHandle(const std::string& path) {
  auto loaded = loc::LoadLocalizationMap(path);
  if (!loaded.ok()) return loaded.status().WithContext("loading the localization map");
  // On the heap and never moved again: the Localizer points into it (localization_map.h).
  auto map = std::make_shared<const loc::LocalizationMap>(std::move(loaded).value());
  LocalizationMapHandle handle;
  handle.index = &map->index();
  handle.p_G_landmarks = map->p_G_landmarks();
  handle.description = path + ": " + std::to_string(map->num_landmarks()) + " landmarks, " +
                       std::to_string(map->num_observations()) + " observations, " +
                       std::to_string(map->num_keyframes()) + " keyframes";
  handle.owner = std::move(map);
  return handle;
}

}  // namespace longmap::daemon
