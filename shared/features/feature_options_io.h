#pragma once

// The yaml form of the features options that engines embed (loc's `localizer.detector` and
// `localizer.brisk`): one reader per options struct, so every tree that holds one reads it with
// the same keys, the struct's field names. Errors (ill-typed value, unknown key) are recorded
// in the reader and reported by its root's Finish() as file:line: key '...'.

#include "shared/core/yaml_options.h"
#include "shared/features/brisk_describer.h"
#include "shared/features/grid_detector.h"

namespace longmap::features {

void ReadGridDetectorOptions(core::YamlOptionsReader* reader, GridDetectorOptions* options);
void ReadBriskDescriberOptions(core::YamlOptionsReader* reader, BriskDescriberOptions* options);

}  // namespace longmap::features
