longmap_add_test(eval_test
  alignment_test.cc association_test.cc ate_test.cc error_statistics_test.cc map_alignment_test.cc
  rpe_test.cc trajectory_evaluation_test.cc
  LIBS longmap::eval)
