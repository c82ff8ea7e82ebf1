#include "shared/loc/localization_map_handle.h"

#include "shared/core/check.h"

namespace longmap::loc {

LocalizationMapHandle MakeLocalizationMapHandle(std::shared_ptr<const LocalizationMap> map,
                                                const std::string& name) {
  LONGMAP_CHECK(map != nullptr, "a map handle needs a map");
  LocalizationMapHandle handle;
  handle.index = &map->index();
  handle.p_G_landmarks = map->p_G_landmarks();
  handle.description = name + ": " + std::to_string(map->num_landmarks()) + " landmarks, " +
                       std::to_string(map->num_observations()) + " observations, " +
                       std::to_string(map->num_keyframes()) + " keyframes";
  handle.owner = std::move(map);
  return handle;
}

core::Expected<LocalizationMapHandle> LoadLocalizationMapHandle(const std::string& path) {
  auto loaded = LoadLocalizationMap(path);
  if (!loaded.ok()) return loaded.status().WithContext("loading the localization map");
  // On the heap and never moved again: the Localizer points into it (localization_map.h).
  return MakeLocalizationMapHandle(
      std::make_shared<const LocalizationMap>(std::move(loaded).value()), path);
}

}  // namespace longmap::loc
