bopeval_add_test(annotate_test SOURCES gt_info_test.cc
  LIBS bopeval_annotate bopeval_render bopeval_dataset)
