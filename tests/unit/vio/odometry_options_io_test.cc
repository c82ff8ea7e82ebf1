// The `vio:` options reader (shared/vio/odometry_options_io.h): every section reaches its fields,
// unknown and ill-typed keys are errors naming file:line:key, invalid values are refused, and the
// two shipped configs that carry the section (config/daemon.yaml, config/mapper/ingest.yaml)
// spell out the same keys with the engine's defaults.

#include <gtest/gtest.h>

#include <set>
#include <string>

#include "shared/core/yaml_options.h"
#include "shared/vio/odometry_options_io.h"

namespace longmap::vio {
namespace {

core::Status Read(const std::string& yaml, OdometryOptions* options) {
  core::Expected<YAML::Node> node = core::LoadYamlString(yaml, "vio.yaml");
  EXPECT_TRUE(node.ok()) << node.status().ToString();
  if (!node.ok()) return node.status();
  core::YamlOptionsReader reader(*node, "vio.yaml");
  return ReadOdometryOptions(&reader, options);
}

// "a.b.c" for every scalar under `node`.
void KeyPaths(const YAML::Node& node, const std::string& prefix, std::set<std::string>* out) {
  for (const auto& entry : node) {
    const std::string key = prefix + entry.first.as<std::string>();
    if (entry.second.IsMap()) {
      KeyPaths(entry.second, key + ".", out);
    } else {
      out->insert(key);
    }
  }
}

std::string Dump(const OdometryOptions& options) {
  return YAML::Dump(OdometryOptionsToYaml(options));
}

TEST(OdometryOptionsIo, EverySectionReachesItsFieldsAndTheRestKeepTheirValues) {
  OdometryOptions options;
  const core::Status status = Read(
      "use_stereo: false\n"
      "frontend:\n"
      "  gyro_prediction: false\n"
      "  detector: {max_features: 321, border_px: 15}\n"
      "  pyramid: {max_level: 4}\n"
      "  klt: {window_size_px: 11}\n"
      "  ransac: {threshold_px: 0.8}\n"
      "  stereo: {depth_prior_m: 5.0, seeded_klt: {max_level: 2}}\n"
      "estimator:\n"
      "  max_keyframes: 9\n"
      "  compute_covariance: false\n"
      "  keyframes: {max_interval_s: 0.4}\n"
      "  landmarks: {max_landmarks: 40, motion: {min_parallax_deg: 2.0}}\n"
      "  optimizer: {huber_px: 2.0, max_iterations: 3}\n"
      "  health: {max_speed_mps: 10.0}\n"
      "init:\n"
      "  max_dead_reckoning_s: 2.0\n"
      "  static_start: {window_s: 0.4, imu: {min_samples: 40}}\n"
      "  dynamic_start: {frames: 7, bootstrap: {min_points: 30}, alignment: {min_scale: 0.01}}\n"
      "  prior: {yaw_sigma_rad: 0.002}\n",
      &options);
  ASSERT_TRUE(status.ok()) << status.ToString();
  const OdometryOptions defaults;
  EXPECT_FALSE(options.use_stereo);
  EXPECT_FALSE(options.frontend.gyro_prediction);
  EXPECT_EQ(options.frontend.tracker.detector.max_features, 321);
  EXPECT_EQ(options.frontend.tracker.detector.border_px, 15);
  EXPECT_EQ(options.frontend.tracker.pyramid.max_level, 4);
  EXPECT_EQ(options.frontend.tracker.klt.window_size_px, 11);
  EXPECT_EQ(options.frontend.tracker.ransac.threshold_px, 0.8);
  EXPECT_EQ(options.frontend.stereo.depth_prior_m, 5.0);
  EXPECT_EQ(options.frontend.stereo.seeded_klt.max_level, 2);
  EXPECT_EQ(options.estimator.max_keyframes, 9);
  EXPECT_FALSE(options.estimator.compute_covariance);
  EXPECT_EQ(options.estimator.keyframes.max_interval_s, 0.4);
  EXPECT_EQ(options.estimator.landmarks.max_landmarks, 40);
  EXPECT_EQ(options.estimator.landmarks.motion.min_parallax_deg, 2.0);
  EXPECT_EQ(options.estimator.optimizer.huber_px, 2.0);
  EXPECT_EQ(options.estimator.optimizer.max_iterations, 3);
  EXPECT_EQ(options.estimator.health.max_speed_mps, 10.0);
  EXPECT_EQ(options.init.max_dead_reckoning_s, 2.0);
  EXPECT_EQ(options.init.static_start.window_s, 0.4);
  EXPECT_EQ(options.init.static_start.imu.min_samples, 40);
  EXPECT_EQ(options.init.dynamic_start.frames, 7);
  EXPECT_EQ(options.init.dynamic_start.bootstrap.min_points, 30);
  EXPECT_EQ(options.init.dynamic_start.alignment.min_scale, 0.01);
  EXPECT_EQ(options.init.prior.yaw_sigma_rad, 0.002);
  // Keys not given keep the value the options had.
  EXPECT_EQ(options.frontend.tracker.detector.grid_cols,
            defaults.frontend.tracker.detector.grid_cols);
  EXPECT_EQ(options.frontend.stereo.klt.max_level, defaults.frontend.stereo.klt.max_level);
  EXPECT_EQ(options.estimator.landmarks.max_window_landmarks,
            defaults.estimator.landmarks.max_window_landmarks);
  EXPECT_EQ(options.estimator.landmarks.stereo.min_parallax_deg,
            defaults.estimator.landmarks.stereo.min_parallax_deg);
  EXPECT_EQ(options.init.prior.tilt_sigma_rad, defaults.init.prior.tilt_sigma_rad);
}

TEST(OdometryOptionsIo, UnknownKeyIsAnErrorNamingFileLineAndKey) {
  OdometryOptions options;
  const core::Status status = Read(
      "estimator:\n"
      "  max_keyframes: 9\n"
      "  landmarks:\n"
      "    max_landmarkz: 40\n",
      &options);
  EXPECT_EQ(status.message(),
            "vio.yaml:4: key 'estimator.landmarks.max_landmarkz' is not a known option");
  EXPECT_EQ(Read("init: {static: {window_s: 1.0}}\n", &options).message(),
            "vio.yaml:1: key 'init.static' is not a known option");
}

TEST(OdometryOptionsIo, IllTypedAndInvalidValuesAreErrors) {
  OdometryOptions options;
  EXPECT_EQ(Read("\nestimator: {max_keyframes: ten}\n", &options).message(),
            "vio.yaml:2: key 'estimator.max_keyframes' must be an integer, got 'ten'");
  EXPECT_EQ(Read("use_stereo: maybe\n", &options).message(),
            "vio.yaml:1: key 'use_stereo' must be a boolean, got 'maybe'");
  EXPECT_EQ(Read("frontend: {detector: 5}\n", &options).message(),
            "vio.yaml:1: key 'frontend.detector' must be a map of keys");
  // Well-typed but invalid: read, and refused by Validate() (the owner's, or Odometry::Create).
  OdometryOptions fresh;
  ASSERT_TRUE(Read("estimator: {max_keyframes: 1}\n", &fresh).ok());
  EXPECT_EQ(fresh.Validate().message(),
            "OdometryOptions: VioEstimatorOptions: field 'max_keyframes': expected >= 2, got "
            "1.000000");
  OdometryOptions fewer_keyframes;
  ASSERT_TRUE(Read("estimator: {max_keyframes: 6}\n", &fewer_keyframes).ok());
  EXPECT_EQ(fewer_keyframes.Validate().message(),
            "OdometryOptions: InitializerOptions.dynamic_start: field 'frames': expected <= the "
            "estimator's max_keyframes (6), got 8");
}

TEST(OdometryOptionsIo, WhatItWritesItReadsBack) {
  OdometryOptions changed;
  changed.use_stereo = false;
  changed.frontend.stereo.seeded_klt.window_size_px = 7;
  changed.estimator.landmarks.max_landmarks = 150;
  changed.init.prior.accel_bias_sigma_mps2 = 0.3;
  const std::string yaml = Dump(changed);
  OdometryOptions read;
  const core::Status status = Read(yaml, &read);
  ASSERT_TRUE(status.ok()) << status.ToString();
  EXPECT_EQ(Dump(read), yaml);
  EXPECT_NE(Dump(OdometryOptions{}), yaml);
}

// The shipped config's `vio:` section: every key of the tree, with `expected`'s values.
void ExpectConfigSpellsOut(const std::string& path, const OdometryOptions& expected) {
  core::Expected<YAML::Node> root = core::LoadYamlFile(path);
  ASSERT_TRUE(root.ok()) << root.status().ToString();
  const YAML::Node section = (*root)["vio"];
  ASSERT_TRUE(section.IsMap()) << path << " has no vio: section";
  std::set<std::string> keys, all_keys;
  KeyPaths(section, "", &keys);
  KeyPaths(OdometryOptionsToYaml(expected), "", &all_keys);
  EXPECT_EQ(keys, all_keys) << path;
  core::YamlOptionsReader reader(section, path);
  OdometryOptions loaded;
  const core::Status status = ReadOdometryOptions(&reader, &loaded);
  ASSERT_TRUE(status.ok()) << status.ToString();
  EXPECT_EQ(Dump(loaded), Dump(expected)) << path;
}

TEST(OdometryOptionsIo, DaemonAndIngestConfigsSpellOutTheSameKeysWithTheDefaults) {
  const std::string source = LONGMAP_SOURCE_DIR;
  ExpectConfigSpellsOut(source + "/config/daemon.yaml", OdometryOptions{});
  // Ingest's one difference (mapper/ingest/ingest.h): the map keeps no state covariance.
  OdometryOptions ingest;
  ingest.estimator.compute_covariance = false;
  ExpectConfigSpellsOut(source + "/config/mapper/ingest.yaml", ingest);
}

}  // namespace
}  // namespace longmap::vio
