longmap_add_test(mapper_test
  join_test.cc keyframing_test.cc landmark_quality_test.cc triangulation_test.cc
  LIBS longmap::mapper longmap_synthetic_map)
longmap_add_test(mapper_optimization_test
  optimization_factors_test.cc optimization_test.cc
  LIBS longmap::mapper longmap::mapper_synthetic)
longmap_add_test(mapper_posegraph_test
  bal_test.cc ceres_solve_test.cc posegraph_g2o_test.cc posegraph_map_test.cc posegraph_optimizer_test.cc
  posegraph_residuals_test.cc
  LIBS longmap::mapper longmap::mapper_synthetic longmap::eval longmap_synthetic_map)
longmap_add_test(mapper_summarization_test summarization_test.cc
  LIBS longmap::mapper longmap::mapper_synthetic)
longmap_add_test(mapper_ingest_test ingest_test.cc LIBS longmap::mapper longmap::sim)
target_compile_definitions(mapper_ingest_test PRIVATE LONGMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
longmap_add_test(mapper_alignment_test
  alignment_test.cc loop_closure_test.cc landmark_merging_test.cc
  LIBS longmap::mapper longmap::eval longmap::mapper_synthetic)
longmap_add_test(mapper_build_pipeline_test build_pipeline_test.cc
  LIBS longmap::mapper longmap::mapper_synthetic)
target_compile_definitions(mapper_build_pipeline_test PRIVATE LONGMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
