bopeval_add_test(dataset_test
  SOURCES json_io_test.cc results_csv_test.cc model_test.cc dataset_params_test.cc
          image_test.cc scene_test.cc targets_test.cc
  LIBS bopeval_dataset fmt::fmt)
