#pragma once

// Joining maps: the missions of several maps side by side in one, unaligned (maplab's
// join_all_maps; anchoring is a later step). Ids are unique across sessions, so nothing is
// renumbered; an id present in both maps is an error, checked before anything moves.

#include "shared/core/status.h"
#include "shared/map/map.h"

namespace longmap::join {

// Moves everything of `source` into `target`. On an id collision `target` is unchanged.
core::Status JoinMaps(map::Map source, map::Map* target);

}  // namespace longmap::join
