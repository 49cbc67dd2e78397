bopeval_add_test(dataset_test
  SOURCES json_io_test.cc results_csv_test.cc results_check_test.cc model_test.cc
          dataset_params_test.cc image_test.cc scene_test.cc targets_test.cc
          multi_sensor_params_test.cc coco_test.cc
  LIBS bopeval_dataset fmt::fmt PkgConfig::SPNG opencv::imgcodecs opencv::imgproc opencv::core)

# libFuzzer harness of the readers (-DBOPEVAL_FUZZ=ON, clang): tests/dataset/run_fuzz.sh.
if(BOPEVAL_FUZZ)
  add_executable(fuzz_readers fuzz_readers.cc)
  target_compile_options(fuzz_readers PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_readers PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_readers PRIVATE bopeval_dataset)
endif()
