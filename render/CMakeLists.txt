# Ray-cast depth rendering (Embree) of object models.
add_library(bopeval_render model_scene.cc renderer.cc)
target_include_directories(bopeval_render PUBLIC ${BOPEVAL_ROOT})
target_link_libraries(bopeval_render
  PUBLIC bopeval_dataset Eigen3::Eigen
  PRIVATE embree TBB::tbb fmt::fmt)
