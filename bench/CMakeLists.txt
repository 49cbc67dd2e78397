add_executable(bench_eval bench_eval.cc)
target_link_libraries(bench_eval PRIVATE bopeval_eval bopeval_metrics bopeval_render fmt::fmt TBB::tbb)
include(${CMAKE_CURRENT_SOURCE_DIR}/mrcnet.cmake)
