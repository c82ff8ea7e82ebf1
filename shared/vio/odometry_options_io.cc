#include "shared/vio/odometry_options_io.h"

#include <memory>
#include <string>
#include <vector>

#include "shared/features/feature_options_io.h"

namespace longmap::vio {
namespace {

// One list of the keys, walked by the reader (core::YamlOptionsReader) and by the writer below:
// `io.Read(key, &field)` and `io.Child(key)` are all either needs.

template <typename Io>
void VisitKlt(Io& io, features::KltOptions* o) {
  io.Read("window_size_px", &o->window_size_px);
  io.Read("max_level", &o->max_level);
  io.Read("max_forward_backward_error_px", &o->max_forward_backward_error_px);
}

template <typename Io>
void VisitFrontend(Io& io, VisualFrontendOptions* o) {
  features::FeatureTrackerOptions& t = o->tracker;
  io.Read("gyro_prediction", &o->gyro_prediction);
  io.Read("reject_outliers", &t.reject_outliers);
  io.Read("min_track_distance_px", &t.min_track_distance_px);
  features::VisitGridDetectorOptions(io.Child("detector"), &t.detector);
  Io& pyramid = io.Child("pyramid");
  pyramid.Read("window_size_px", &t.pyramid.window_size_px);
  pyramid.Read("max_level", &t.pyramid.max_level);
  VisitKlt(io.Child("klt"), &t.klt);
  Io& ransac = io.Child("ransac");
  ransac.Read("threshold_px", &t.ransac.threshold_px);
  ransac.Read("max_iterations", &t.ransac.max_iterations);
  Io& stereo = io.Child("stereo");
  stereo.Read("depth_prior_m", &o->stereo.depth_prior_m);
  stereo.Read("max_epipolar_error_px", &o->stereo.max_epipolar_error_px);
  VisitKlt(stereo.Child("klt"), &o->stereo.klt);
  VisitKlt(stereo.Child("seeded_klt"), &o->stereo.seeded_klt);
}

template <typename Io>
void VisitTriangulation(Io& io, TriangulationOptions* o) {
  io.Read("min_parallax_deg", &o->min_parallax_deg);
  io.Read("min_distance_m", &o->min_distance_m);
  io.Read("max_distance_m", &o->max_distance_m);
  io.Read("max_ray_error_deg", &o->max_ray_error_deg);
}

template <typename Io>
void VisitEstimator(Io& io, VioEstimatorOptions* o) {
  io.Read("max_keyframes", &o->max_keyframes);
  io.Read("default_sigma_px", &o->default_sigma_px);
  io.Read("compute_covariance", &o->compute_covariance);
  Io& keyframes = io.Child("keyframes");
  keyframes.Read("min_parallax_px", &o->keyframes.min_parallax_px);
  keyframes.Read("min_shared_ratio", &o->keyframes.min_shared_ratio);
  keyframes.Read("max_interval_s", &o->keyframes.max_interval_s);
  keyframes.Read("min_interval_s", &o->keyframes.min_interval_s);
  Io& landmarks = io.Child("landmarks");
  landmarks.Read("max_landmarks", &o->landmarks.max_landmarks);
  landmarks.Read("max_window_landmarks", &o->landmarks.max_window_landmarks);
  VisitTriangulation(landmarks.Child("stereo"), &o->landmarks.stereo);
  VisitTriangulation(landmarks.Child("motion"), &o->landmarks.motion);
  Io& optimizer = io.Child("optimizer");
  optimizer.Read("huber_px", &o->optimizer.huber_px);
  optimizer.Read("max_iterations", &o->optimizer.max_iterations);
  optimizer.Read("max_mono_iterations", &o->optimizer.max_mono_iterations);
  optimizer.Read("max_newest_only_iterations", &o->optimizer.max_newest_only_iterations);
  optimizer.Read("max_reprojection_error_px", &o->optimizer.max_reprojection_error_px);
  optimizer.Read("min_distance_m", &o->optimizer.min_distance_m);
  optimizer.Read("max_gyro_bias_drift_radps", &o->optimizer.max_gyro_bias_drift_radps);
  optimizer.Read("max_accel_bias_drift_mps2", &o->optimizer.max_accel_bias_drift_mps2);
  Io& health = io.Child("health");
  health.Read("min_tracked_landmarks", &o->health.min_tracked_landmarks);
  health.Read("max_weak_frames", &o->health.max_weak_frames);
  health.Read("max_speed_mps", &o->health.max_speed_mps);
  health.Read("max_gyro_bias_radps", &o->health.max_gyro_bias_radps);
  health.Read("max_accel_bias_mps2", &o->health.max_accel_bias_mps2);
  health.Read("max_imu_chi2", &o->health.max_imu_chi2);
  health.Read("max_bad_imu_frames", &o->health.max_bad_imu_frames);
}

template <typename Io>
void VisitInit(Io& io, InitializerOptions* o) {
  io.Read("max_dead_reckoning_s", &o->max_dead_reckoning_s);
  Io& still = io.Child("static_start");
  StaticStartOptions& s = o->static_start;
  still.Read("window_s", &s.window_s);
  still.Read("max_image_motion_px", &s.max_image_motion_px);
  still.Read("min_features", &s.min_features);
  Io& imu = still.Child("imu");
  imu.Read("max_accel_std_mps2", &s.imu.max_accel_std_mps2);
  imu.Read("max_gyro_std_radps", &s.imu.max_gyro_std_radps);
  imu.Read("max_gravity_error_mps2", &s.imu.max_gravity_error_mps2);
  imu.Read("min_samples", &s.imu.min_samples);
  Io& moving = io.Child("dynamic_start");
  DynamicStartOptions& d = o->dynamic_start;
  moving.Read("window_s", &d.window_s);
  moving.Read("mono_window_s", &d.mono_window_s);
  moving.Read("min_mono_accel_std_mps2", &d.min_mono_accel_std_mps2);
  moving.Read("frames", &d.frames);
  moving.Read("attempt_stride", &d.attempt_stride);
  moving.Read("refinement_rounds", &d.refinement_rounds);
  Io& bootstrap = moving.Child("bootstrap");
  bootstrap.Read("min_parallax_px", &d.bootstrap.min_parallax_px);
  bootstrap.Read("min_points", &d.bootstrap.min_points);
  bootstrap.Read("max_iterations", &d.bootstrap.max_iterations);
  bootstrap.Read("max_rms_whitened_error", &d.bootstrap.max_rms_whitened_error);
  Io& alignment = moving.Child("alignment");
  alignment.Read("max_gravity_error", &d.alignment.max_gravity_error);
  alignment.Read("min_scale", &d.alignment.min_scale);
  alignment.Read("max_scale_relative_sigma", &d.alignment.max_scale_relative_sigma);
  alignment.Read("gravity_refinement_iterations", &d.alignment.gravity_refinement_iterations);
  alignment.Read("accel_bias_weight", &d.alignment.accel_bias_weight);
  Io& prior = io.Child("prior");
  prior.Read("position_sigma_m", &o->prior.position_sigma_m);
  prior.Read("yaw_sigma_rad", &o->prior.yaw_sigma_rad);
  prior.Read("tilt_sigma_rad", &o->prior.tilt_sigma_rad);
  prior.Read("velocity_sigma_mps", &o->prior.velocity_sigma_mps);
  prior.Read("velocity_sigma_mono_mps", &o->prior.velocity_sigma_mono_mps);
  prior.Read("gyro_bias_sigma_radps", &o->prior.gyro_bias_sigma_radps);
  prior.Read("accel_bias_sigma_mps2", &o->prior.accel_bias_sigma_mps2);
}

template <typename Io>
void VisitOdometry(Io& io, OdometryOptions* o) {
  io.Read("use_stereo", &o->use_stereo);
  VisitFrontend(io.Child("frontend"), &o->frontend);
  VisitEstimator(io.Child("estimator"), &o->estimator);
  VisitInit(io.Child("init"), &o->init);
}

// Writes what the reader would read: Read stores the value under the key.
class YamlWriter {
 public:
  explicit YamlWriter(YAML::Node node) : node_(node) {}

  template <typename T>
  void Read(const std::string& key, const T* value) {
    node_[key] = *value;
  }
  YamlWriter& Child(const std::string& key) {
    children_.push_back(std::make_unique<YamlWriter>(node_[key]));
    return *children_.back();
  }

 private:
  YAML::Node node_;
  std::vector<std::unique_ptr<YamlWriter>> children_;
};

}  // namespace

core::Status ReadOdometryOptions(core::YamlOptionsReader* reader, OdometryOptions* options) {
  VisitOdometry(*reader, options);
  return reader->Finish();
}

YAML::Node OdometryOptionsToYaml(const OdometryOptions& options) {
  YAML::Node root(YAML::NodeType::Map);
  YamlWriter writer(root);
  OdometryOptions copy = options;
  VisitOdometry(writer, &copy);
  return root;
}

}  // namespace longmap::vio
