#pragma once

// The yaml form of the features options that engines embed (vio's `vio.frontend.detector`, loc's
// `localizer.detector` and `localizer.brisk`): one key list per options struct, so every tree that
// holds one reads it with the same keys, the struct's field names. Errors (ill-typed value,
// unknown key) are recorded in the reader and reported by its root's Finish() as
// file:line: key '...'.
//
// The key list is a template over the visitor, `io.Read(key, &field)`, so the same list also
// serves a writer that spells out every key with its value (shared/vio/odometry_options_io.cc).

#include "shared/core/yaml_options.h"
#include "shared/features/brisk_describer.h"
#include "shared/features/grid_detector.h"

namespace longmap::features {

template <typename Io>
void VisitGridDetectorOptions(Io& io, GridDetectorOptions* options) {
  io.Read("max_features", &options->max_features);
  io.Read("grid_cols", &options->grid_cols);
  io.Read("grid_rows", &options->grid_rows);
  io.Read("nms_radius_px", &options->nms_radius_px);
  io.Read("fast_threshold", &options->fast_threshold);
  io.Read("min_fast_threshold", &options->min_fast_threshold);
  io.Read("border_px", &options->border_px);
}

inline void ReadGridDetectorOptions(core::YamlOptionsReader* reader,
                                    GridDetectorOptions* options) {
  VisitGridDetectorOptions(*reader, options);
}
void ReadBriskDescriberOptions(core::YamlOptionsReader* reader, BriskDescriberOptions* options);

}  // namespace longmap::features
