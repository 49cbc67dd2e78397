add_executable(bopeval main.cc)
target_link_libraries(bopeval PRIVATE bopeval_eval bopeval_dataset CLI11::CLI11 fmt::fmt TBB::tbb)
install(TARGETS bopeval)
