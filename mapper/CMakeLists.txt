# The offline toolkit's algorithms as library longmap_mapper; cli/ is the `longmap` command, a
# dispatcher plus one file per subcommand.
longmap_add_library(mapper
  SOURCES
    alignment/mission_alignment.cc
    alignment/transform_ransac.cc
    bal/bal_problem.cc
    bal/bal_solver.cc
    build_pipeline/build_pipeline.cc
    build_pipeline/pipeline_options.cc
    ceres_solve.cc
    ingest/ingest.cc
    ingest/ingest_landmarks.cc
    ingest/ingest_options.cc
    join.cc
    keyframing.cc
    landmark_merging/landmark_merging.cc
    landmark_quality.cc
    loop_closure/loop_detection.cc
    loop_closure/place_database.cc
    loop_closure/relaxation.cc
    optimization/gauge_manifold.cc
    optimization/point_reprojection_factor.cc
    optimization/visual_inertial_optimizer.cc
    posegraph/factors.cc
    posegraph/g2o_io.cc
    posegraph/initialization.cc
    posegraph/map_pose_graph.cc
    posegraph/optimizer.cc
    posegraph/pose_graph.cc
    posegraph/residuals.cc
    posegraph/synthetic_pose_graph.cc
    summarization/coverage_selection.cc
    summarization/landmark_summarization.cc
    triangulation.cc
  DEPS longmap::core longmap::sensors longmap::map longmap::vio longmap::features longmap::io
       longmap::eval longmap::loc Ceres::ceres)
# Landmark summarization (summarization/) solves its ILP with CBC (coinor-libcbc-dev).
find_package(PkgConfig REQUIRED)
pkg_check_modules(LONGMAP_CBC REQUIRED IMPORTED_TARGET cbc osi-clp)
target_link_libraries(longmap_mapper PRIVATE PkgConfig::LONGMAP_CBC)

# The synthetic VI map of the optimizer's tests and `longmap bench-ba` (not part of longmap_mapper).
add_library(longmap_synthetic_vi_map optimization/synthetic_vi_map.cc)
target_link_libraries(longmap_synthetic_vi_map PUBLIC longmap::mapper)
# Multi-session synthetic maps of the alignment / loop-closure / pipeline tests (not in longmap_mapper).
add_library(longmap_synthetic_sessions build_pipeline/synthetic_sessions.cc)
target_link_libraries(longmap_synthetic_sessions PUBLIC longmap::mapper)

add_subdirectory(cli)
