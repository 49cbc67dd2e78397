# The synthetic dataset generator; also the `bopeval synth` glue (cli/synth_command.cc).
bopeval_add_test(synth_test
  SOURCES synth_test.cc synth_coco_test.cc
  LIBS bopeval_cli bopeval_synth bopeval_annotate bopeval_eval bopeval_metrics bopeval_render
       bopeval_dataset CLI11::CLI11 fmt::fmt TBB::tbb)
