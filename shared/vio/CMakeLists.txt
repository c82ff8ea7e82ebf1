longmap_add_library(vio
  SOURCES imu_buffer.cc imu_factor.cc imu_preintegration.cc initialization.cc initializer.cc
          keyframe_selector.cc
          marginalization.cc odometry.cc odometry_options_io.cc pose_manifold.cc reprojection_factor.cc triangulation.cc
          state_covariance.cc vio_estimator.cc vio_types.cc visual_bootstrap.cc window_landmarks.cc
          window_optimizer.cc visual_frontend.cc
  DEPS longmap::core longmap::sensors longmap::features Ceres::ceres)
