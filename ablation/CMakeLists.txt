# The ablation driver (`bopeval ablate`): runs, scores and reports variants of a model.
add_library(bopeval_ablation ablation.cc training.cc)
target_include_directories(bopeval_ablation PUBLIC ${BOPEVAL_ROOT})
target_link_libraries(bopeval_ablation
  PUBLIC bopeval_model_runner bopeval_eval bopeval_reports bopeval_synth bopeval_dataset
  PRIVATE fmt::fmt)
# Where the training and export scripts are (overridden at run time by $BOPEVAL_MRCNET_DIR).
target_compile_definitions(bopeval_ablation PRIVATE BOPEVAL_SOURCE_DIR="${BOPEVAL_ROOT}")
