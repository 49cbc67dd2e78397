# The synthetic dataset generator; also builds the `bopeval synth` glue (cli/synth_command.cc).
bopeval_add_test(synth_test
  SOURCES synth_test.cc
  LIBS bopeval_cli bopeval_gt_info bopeval_eval bopeval_metrics bopeval_render bopeval_dataset
       CLI11::CLI11 fmt::fmt TBB::tbb)
