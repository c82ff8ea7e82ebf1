#pragma once

// The `vio:` section of config/daemon.yaml and config/mapper/ingest.yaml (both list every key
// with its default and unit): one reader for both products, so a robot's tuning is written once.
// The keys mirror OdometryOptions' fields:
//
//   vio:
//     use_stereo
//     frontend:  gyro_prediction, reject_outliers, min_track_distance_px,
//                detector: {...}, pyramid: {...}, klt: {...}, ransac: {...},
//                stereo: {depth_prior_m, max_epipolar_error_px, klt: {...}, seeded_klt: {...}}
//     estimator: max_keyframes, default_sigma_px, compute_covariance,
//                keyframes: {...}, landmarks: {..., stereo: {...}, motion: {...}},
//                optimizer: {...}, health: {...}
//     init:      max_dead_reckoning_s, static_start: {..., imu: {...}},
//                dynamic_start: {..., bootstrap: {...}, alignment: {...}}, prior: {...}
//
// Every key is optional (absent: the value already in the options); an unknown or ill-typed key
// is an error naming file:line:key (core::YamlOptionsReader).

#include <yaml-cpp/yaml.h>

#include "shared/core/status.h"
#include "shared/core/yaml_options.h"
#include "shared/vio/odometry.h"

namespace longmap::vio {

// Reads the keys of `reader`, the reader of the `vio:` section, into *options. Returns the first
// error anywhere in the reader's tree, else the first unknown key of the section. The values are
// checked by OdometryOptions::Validate(), which the owner's Validate() calls (DaemonOptions,
// IngestOptions) and Odometry::Create runs.
core::Status ReadOdometryOptions(core::YamlOptionsReader* reader, OdometryOptions* options);

// The same keys as a yaml map with the values of `options`: what a config that spells out every
// key holds (the shipped configs are checked against it).
YAML::Node OdometryOptionsToYaml(const OdometryOptions& options);

}  // namespace longmap::vio
