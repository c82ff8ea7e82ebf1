# The offline toolkit's algorithms as library longmap_mapper, one folder per step of the chain and
# one namespace per folder (solve/: the Ceres plumbing the solving steps share); cli/ is the
# `longmap` command, a dispatcher plus one file per subcommand.
longmap_add_library(mapper
  SOURCES
    alignment/mission_alignment.cc
    alignment/transform_ransac.cc
    bal/bal_problem.cc
    bal/bal_solver.cc
    build_pipeline/build_pipeline.cc
    build_pipeline/pipeline_options.cc
    ingest/ingest.cc
    ingest/ingest_landmarks.cc
    ingest/ingest_options.cc
    join/join.cc
    keyframing/keyframing.cc
    landmark_merging/landmark_merging.cc
    landmark_quality/landmark_quality.cc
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
    solve/ceres_solve.cc
    summarization/coverage_selection.cc
    summarization/landmark_summarization.cc
    triangulation/triangulation.cc
  DEPS longmap::core longmap::sensors longmap::map longmap::vio longmap::features longmap::io
       longmap::eval longmap::loc Ceres::ceres)
# Landmark summarization (summarization/) solves its ILP with CBC (coinor-libcbc-dev).
find_package(PkgConfig REQUIRED)
pkg_check_modules(LONGMAP_CBC REQUIRED IMPORTED_TARGET cbc osi-clp)
target_link_libraries(longmap_mapper PRIVATE PkgConfig::LONGMAP_CBC)

# Synthetic data with known truth in the mapper's types (synthetic/): pose graphs, VI maps and
# multi-session maps, for the tests and the benchmark commands (`posegraph --synthetic`,
# `bench-ba`). Not part of longmap_mapper, and longmapd links none of it
# (tests/unit/daemon: daemon_links_no_synthetic_data).
longmap_add_library(mapper_synthetic
  SOURCES synthetic/synthetic_pose_graph.cc synthetic/synthetic_vi_map.cc
          synthetic/synthetic_sessions.cc
  DEPS longmap::mapper)

add_subdirectory(cli)
