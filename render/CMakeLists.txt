# Ray-cast depth rendering (Embree) of object models.
add_library(bopeval_render model_scene.cc procedural_mesh.cc renderer.cc)
target_include_directories(bopeval_render PUBLIC ${BOPEVAL_ROOT})
target_link_libraries(bopeval_render
  PUBLIC bopeval_dataset Eigen3::Eigen
  PRIVATE embree TBB::tbb fmt::fmt)

# scene_gt_info / GT masks (calc_gt_info.py, calc_gt_masks.py). A separate target because it
# needs the visibility test of bopeval_metrics, which itself links bopeval_render.
add_library(bopeval_gt_info gt_info.cc synth.cc synth_predictions.cc)
target_include_directories(bopeval_gt_info PUBLIC ${BOPEVAL_ROOT})
target_link_libraries(bopeval_gt_info PUBLIC bopeval_render bopeval_metrics bopeval_dataset
  PRIVATE TBB::tbb fmt::fmt)
