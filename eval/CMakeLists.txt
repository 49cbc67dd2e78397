# The protocols: errors, GT validity, matching, scores, BOP'19 AR, BOP'24 mAP, ADD(-S) and AUC.
add_library(bopeval_eval bop19.cc bop24.cc coco_eval.cc error_records.cc error_type.cc errors_stage.cc
  eval_data.cc paper_metrics.cc scores_stage.cc shard_parts.cc vsd_errors.cc)
target_include_directories(bopeval_eval PUBLIC ${BOPEVAL_ROOT})
target_link_libraries(bopeval_eval PUBLIC bopeval_dataset bopeval_symmetry bopeval_metrics
  bopeval_render PRIVATE TBB::tbb fmt::fmt)
