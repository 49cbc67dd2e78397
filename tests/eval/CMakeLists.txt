# The golden LM-O BOP'24 files are stored gzip-compressed (tests/data/lmo_bop24).
find_package(ZLIB REQUIRED)
bopeval_add_test(eval_test
  SOURCES golden_parity_test.cc scores_stage_test.cc bop24_test.cc paper_metrics_test.cc
          multi_sensor_test.cc coco_eval_test.cc
  LIBS bopeval_eval bopeval_synth ZLIB::ZLIB fmt::fmt)

# The parts-folder reading of `bopeval merge` (eval/shard_parts.h) under libFuzzer
# (-DBOPEVAL_FUZZ=ON, clang): tests/dataset/run_fuzz.sh runs it as the shard_parts target.
# In a plain build the same harness runs over its seeds and variants of them as a test.
file(GLOB BOPEVAL_SHARD_PARTS_SEEDS ${BOPEVAL_TEST_DATA}/fuzz_seeds/shard_parts_*.txt)
if(BOPEVAL_FUZZ)
  add_executable(fuzz_shard_parts fuzz_shard_parts.cc)
  target_compile_options(fuzz_shard_parts PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_shard_parts PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_shard_parts PRIVATE bopeval_eval bopeval_dataset)
else()
  add_executable(fuzz_shard_parts_replay fuzz_shard_parts.cc fuzz_replay_main.cc)
  target_link_libraries(fuzz_shard_parts_replay PRIVATE bopeval_eval bopeval_dataset)
  add_test(NAME fuzz_shard_parts_replay
           COMMAND fuzz_shard_parts_replay ${BOPEVAL_SHARD_PARTS_SEEDS})
  set_tests_properties(fuzz_shard_parts_replay PROPERTIES LABELS eval)
endif()
