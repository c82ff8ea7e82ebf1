#include "daemon/map_loader.h"

#include <memory>

#include "shared/eval/alignment.h"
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
  std::vector<Eigen::Vector3d> p_G;
  std::vector<Eigen::Vector3d> p_W;
  for (const loc::LocalizationKeyframe& k : map->keyframes()) {
    if (!k.T_W_I_ground_truth) continue;
    p_G.push_back(k.T_G_I.t());
    p_W.push_back(k.T_W_I_ground_truth->t());
  }
  if (p_G.size() >= 3) {
    auto aligned = eval::AlignUmeyama(p_G, p_W, /*with_scale=*/false);
    if (aligned.ok()) handle.T_W_G_ground_truth = aligned->T_G_E;  // p_W = T * p_G
  }
  handle.owner = std::move(map);
  return handle;
}

}  // namespace longmap::daemon
