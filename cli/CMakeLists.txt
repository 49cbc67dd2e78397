# The subcommands as a library (cli/command.h), so that tests can drive them in-process.
add_library(bopeval_cli ablate_command.cc check_command.cc coco_command.cc command.cc
  eval_commands.cc gt_info_command.cc
  merge_command.cc mrcnet_samples_command.cc paper_commands.cc report_commands.cc run_command.cc
  synth_command.cc)
target_include_directories(bopeval_cli PUBLIC ${BOPEVAL_ROOT})
target_link_libraries(bopeval_cli
  PUBLIC bopeval_ablation bopeval_reports bopeval_model_runner bopeval_eval bopeval_synth
         bopeval_annotate bopeval_render bopeval_dataset CLI11::CLI11 TBB::tbb
  PRIVATE fmt::fmt)

add_executable(bopeval main.cc)
target_link_libraries(bopeval PRIVATE bopeval_cli)
install(TARGETS bopeval)
