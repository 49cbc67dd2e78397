bopeval_add_test(render_test
  SOURCES renderer_test.cc gt_info_test.cc
  LIBS bopeval_render bopeval_gt_info bopeval_dataset)
# The VSD test lives in tests/metrics/ but is built here (it needs the renderer).
bopeval_add_test(vsd_test
  SOURCES ../metrics/vsd_test.cc
  LIBS bopeval_metrics bopeval_render bopeval_dataset)
