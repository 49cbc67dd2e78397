bopeval_add_test(core_test SOURCES camera_test.cc names_test.cc numeric_test.cc pose_test.cc progress_test.cc shard_test.cc
  LIBS bopeval_core bopeval_dataset)
