bopeval_add_test(metrics_test SOURCES pose_error_test.cc vsd_test.cc
  LIBS bopeval_metrics bopeval_render bopeval_dataset)
