#Shared plumbing and core types : input errors, numerics, progress, Pose.
add_library(bopeval_core camera.cc input_error.cc names.cc numeric.cc progress.cc shard.cc)
    target_include_directories(bopeval_core PUBLIC ${BOPEVAL_ROOT})
        target_link_libraries(bopeval_core PUBLIC Eigen3::Eigen PRIVATE fmt::fmt)
