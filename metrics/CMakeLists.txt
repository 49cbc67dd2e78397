add_library(bopeval_metrics nn_index.cc pose_error.cc visibility.cc vsd.cc)
target_include_directories(bopeval_metrics PUBLIC ${BOPEVAL_ROOT} PRIVATE ${NANOFLANN_INCLUDE_DIR})
target_link_libraries(bopeval_metrics PUBLIC bopeval_dataset bopeval_symmetry bopeval_render Eigen3::Eigen PRIVATE TBB::tbb)
