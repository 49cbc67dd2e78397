add_executable(bopeval main.cc cli_util.cc gt_info_command.cc)
target_link_libraries(bopeval PRIVATE bopeval_eval bopeval_gt_info bopeval_render bopeval_dataset CLI11::CLI11 fmt::fmt TBB::tbb)
install(TARGETS bopeval)
