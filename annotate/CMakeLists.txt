# GT annotation: scene_gt_info.json, mask/, mask_visib/ (calc_gt_info.py, calc_gt_masks.py).
add_library(bopeval_annotate gt_info.cc gt_info_pipeline.cc)
target_include_directories(bopeval_annotate PUBLIC ${BOPEVAL_ROOT})
target_link_libraries(bopeval_annotate PUBLIC bopeval_metrics bopeval_render bopeval_dataset
  PRIVATE TBB::tbb fmt::fmt)
