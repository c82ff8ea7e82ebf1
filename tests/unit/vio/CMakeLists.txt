# Synthetic visual-inertial scenes for the estimator's tests and benchmark (tests/ only).
add_library(longmap_vio_synthetic synthetic_vio_scene.cc vio_run.cc)
target_include_directories(longmap_vio_synthetic PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(longmap_vio_synthetic PUBLIC longmap::vio longmap::eval longmap_build_options)

longmap_add_test(vio_test
  factor_jacobians_test.cc imu_preintegration_test.cc initialization_test.cc marginalization_test.cc
  visual_bootstrap_test.cc vio_estimator_test.cc
  LIBS longmap::vio longmap_vio_synthetic)
longmap_add_test(vio_covariance_test state_covariance_test.cc
  LIBS longmap::vio longmap_vio_synthetic)
longmap_add_test(vio_frontend_test visual_frontend_test.cc ../features/textured_scene.cc
  LIBS longmap::vio opencv_imgproc)
# Long runs, landmark starvation and nuisances (few features, blur, lighting).
longmap_add_test(vio_robustness_test landmark_budget_test.cc long_run_test.cc rendered_nuisance_test.cc
  corridor_scene.cc rendered_walk.cc
  LIBS longmap::vio longmap::sim longmap_vio_synthetic)
# The engine (odometry.h) against its parts by hand on a rendered walk, and its options reader with
# the shipped configs that carry a `vio:` section.
longmap_add_test(vio_odometry_test odometry_test.cc odometry_options_io_test.cc rendered_walk.cc
  LIBS longmap::vio longmap::sim longmap_vio_synthetic)
target_compile_definitions(vio_odometry_test PRIVATE LONGMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
