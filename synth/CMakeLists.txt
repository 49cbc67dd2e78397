# Synthetic BOP datasets: procedural meshes, scenes, predictions, detections.
add_library(bopeval_synth procedural_mesh.cc synth.cc synth_coco.cc synth_layouts.cc
  synth_predictions.cc)
target_include_directories(bopeval_synth PUBLIC ${BOPEVAL_ROOT})
target_link_libraries(bopeval_synth PUBLIC bopeval_annotate bopeval_render bopeval_dataset
  PRIVATE TBB::tbb fmt::fmt)
