# The ablation driver (`bopeval ablate`): runs, scores and reports variants of a model.
add_library(bopeval_ablation ablation.cc)
target_include_directories(bopeval_ablation PUBLIC ${BOPEVAL_ROOT})
target_link_libraries(bopeval_ablation
  PUBLIC bopeval_model_runner bopeval_eval bopeval_reports bopeval_dataset
  PRIVATE fmt::fmt)
