# The bopeval binary end to end.
bopeval_add_test(cli_test SOURCES cli_test.cc multi_sensor_cli_test.cc coco_command_test.cc
  LIBS bopeval_dataset fmt::fmt)
add_dependencies(cli_test bopeval)

# Sharded runs and `bopeval merge` through the binary.
# shard_integrity_test.cc: the parts' integrity checks and what a merge refuses to trust
# (issue 26); the marker plugin shows whether a manifest's --plugin gets loaded.
bopeval_add_test(shard_test SOURCES shard_test.cc shard_integrity_test.cc
  LIBS bopeval_dataset fmt::fmt)
target_compile_definitions(shard_test PRIVATE
  BOPEVAL_TEST_MARKER_PLUGIN="$<TARGET_FILE:bopeval_test_marker_plugin>")
add_dependencies(shard_test bopeval bopeval_test_marker_plugin)

# The subcommands' glue in-process, each on a CLI11 app of its own.
bopeval_add_test(cli_glue_test
  SOURCES paper_commands_test.cc run_command_test.cc eval_commands_test.cc check_command_test.cc
  LIBS bopeval_cli bopeval_model_runner bopeval_eval bopeval_dataset CLI11::CLI11 TBB::tbb
       fmt::fmt)
