# The offline toolkit's algorithms as library longmap_mapper; cli/ is the `longmap` command, a
# dispatcher plus one file per subcommand.
longmap_add_library(mapper
  SOURCES join.cc keyframing.cc landmark_quality.cc triangulation.cc
  DEPS longmap::core longmap::sensors longmap::map)

add_subdirectory(cli)
# Pose graphs (g2o, chordal initialization, switchable constraints) and the BAL solver.
target_sources(longmap_mapper PRIVATE
  posegraph/factors.cc posegraph/g2o_io.cc posegraph/initialization.cc
  posegraph/map_pose_graph.cc posegraph/optimizer.cc posegraph/pose_graph.cc
  posegraph/residuals.cc posegraph/synthetic_pose_graph.cc)
target_link_libraries(longmap_mapper PUBLIC longmap::vio Ceres::ceres)
# Full-batch visual-inertial optimization (mapper/optimization/).
target_sources(longmap_mapper PRIVATE
  optimization/gauge_manifold.cc optimization/point_reprojection_factor.cc
  optimization/visual_inertial_optimizer.cc)
target_link_libraries(longmap_mapper PUBLIC longmap::vio Ceres::ceres)
# The synthetic VI map of the optimizer's tests and `longmap bench-ba` (not part of longmap_mapper).
add_library(longmap_synthetic_vi_map optimization/synthetic_vi_map.cc)
target_link_libraries(longmap_synthetic_vi_map PUBLIC longmap::mapper)
target_sources(longmap_mapper PRIVATE ingest.cc ingest_landmarks.cc ingest_options.cc)
target_link_libraries(longmap_mapper PUBLIC longmap::vio longmap::features longmap::io longmap::eval)
target_sources(longmap_mapper PRIVATE bal/bal_problem.cc bal/bal_solver.cc)
# Landmark summarization (mapper/summarization/): the ILP is solved with CBC (coinor-libcbc-dev).
find_package(PkgConfig REQUIRED)
pkg_check_modules(LONGMAP_CBC REQUIRED IMPORTED_TARGET cbc osi-clp)
target_sources(longmap_mapper PRIVATE
  summarization/coverage_selection.cc summarization/landmark_summarization.cc)
target_link_libraries(longmap_mapper PRIVATE PkgConfig::LONGMAP_CBC)
# Mission alignment, loop closure + relaxation, landmark merging, the build pipeline.
target_sources(longmap_mapper PRIVATE
  alignment/mission_alignment.cc alignment/transform_ransac.cc
  landmark_merging/landmark_merging.cc
  loop_closure/loop_detection.cc loop_closure/place_database.cc loop_closure/relaxation.cc)
target_link_libraries(longmap_mapper PUBLIC longmap::loc longmap::eval)
# Multi-session synthetic maps of the alignment / loop-closure / pipeline tests (not in longmap_mapper).
add_library(longmap_synthetic_sessions build_pipeline/synthetic_sessions.cc)
target_link_libraries(longmap_synthetic_sessions PUBLIC longmap::mapper)
target_sources(longmap_mapper PRIVATE build_pipeline/build_pipeline.cc build_pipeline/pipeline_options.cc)
