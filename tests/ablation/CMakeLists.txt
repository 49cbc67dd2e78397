# The ablation driver (ablation/ablation.h) and `bopeval ablate` (cli/ablate_command.cc).
bopeval_add_test(ablation_test
  SOURCES ablation_test.cc
  LIBS bopeval_ablation bopeval_cli bopeval_model_runner bopeval_reports bopeval_eval
       bopeval_render bopeval_dataset CLI11::CLI11 fmt::fmt TBB::tbb)
target_compile_definitions(ablation_test PRIVATE
  BOPEVAL_TEST_MARKER_PLUGIN="$<TARGET_FILE:bopeval_test_marker_plugin>")
add_dependencies(ablation_test bopeval_test_marker_plugin)

# libFuzzer harness of the ablation config reader (-DBOPEVAL_FUZZ=ON, clang):
# tests/dataset/run_fuzz.sh runs it as the ablation_config target when it is built.
if(BOPEVAL_FUZZ)
  add_executable(fuzz_ablation_config fuzz_ablation_config.cc)
  target_compile_options(fuzz_ablation_config PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_ablation_config PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_ablation_config PRIVATE bopeval_ablation bopeval_dataset)
endif()
