add_library(bopeval_eval bop19.cc error_records.cc error_type.cc errors_stage.cc eval_data.cc
  scores_stage.cc vsd_errors.cc)
target_include_directories(bopeval_eval PUBLIC ${BOPEVAL_ROOT})
target_link_libraries(bopeval_eval PUBLIC bopeval_dataset bopeval_symmetry bopeval_metrics
  bopeval_render PRIVATE TBB::tbb fmt::fmt)

# BOP'24 6D detection (mAP) and the papers' ADD(-S) / AUC metrics.
add_library(bopeval_paper bop24.cc paper_metrics.cc)
target_include_directories(bopeval_paper PUBLIC ${BOPEVAL_ROOT})
target_link_libraries(bopeval_paper PUBLIC bopeval_eval PRIVATE TBB::tbb fmt::fmt)
