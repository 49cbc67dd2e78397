# Plugins for the plugin-loading test (header-only API: they link nothing of bopeval).
add_library(bopeval_test_runner_plugin MODULE test_plugin.cc)
target_include_directories(bopeval_test_runner_plugin PRIVATE ${BOPEVAL_ROOT})
target_link_libraries(bopeval_test_runner_plugin PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json)
add_library(bopeval_test_marker_plugin MODULE test_marker_plugin.cc)
target_include_directories(bopeval_test_marker_plugin PRIVATE ${BOPEVAL_ROOT})
target_link_libraries(bopeval_test_marker_plugin PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json)
add_library(bopeval_test_not_a_plugin MODULE test_not_a_plugin.cc)

# The runner API, registry, plugins, csv/command runners and driver (here), MRC-Net (mrcnet/).
# runner_test.cc reads the gzip-compressed LM-O detections (tests/data/lmo_detections).
find_package(ZLIB REQUIRED)
bopeval_add_test(model_runner_test
  SOURCES runner_test.cc mrcnet/geometry_test.cc mrcnet/mrcnet_fixture_test.cc
          mrcnet/mrcnet_switches_test.cc
  LIBS bopeval_model_runner bopeval_dataset bopeval_render ZLIB::ZLIB fmt::fmt)
target_compile_definitions(model_runner_test PRIVATE
  BOPEVAL_TEST_PLUGIN="$<TARGET_FILE:bopeval_test_runner_plugin>"
  BOPEVAL_TEST_NOT_A_PLUGIN="$<TARGET_FILE:bopeval_test_not_a_plugin>")
add_dependencies(model_runner_test bopeval_test_runner_plugin bopeval_test_not_a_plugin)

# `bopeval synth` + `bopeval run --runner mrcnet --eval` through the binary, on the synth
# fixture network (tests/data/mrcnet_synth_fixture), TTA on and off.
bopeval_add_test(mrcnet_synth_test
  SOURCES mrcnet/mrcnet_synth_test.cc
  LIBS bopeval_dataset fmt::fmt)
add_dependencies(mrcnet_synth_test bopeval)

# The libtorch backend against the fixture's expected outputs (TorchScript traces of the
# fixture network: tests/data/mrcnet_fixture_torchscript). Only with -DBOPEVAL_WITH_TORCH=ON
# and libtorch found.
if(BOPEVAL_HAVE_TORCH)
  bopeval_add_test(torch_backend_test
    SOURCES mrcnet/torch_backend_test.cc
    LIBS bopeval_model_runner bopeval_dataset bopeval_render fmt::fmt)
endif()

# The clf-ceiling runner (model_runner/clf_ceiling_runner.h): rotation bins, translation
# cells, options, and its BOP'19 AR per K on a small synthetic dataset.
bopeval_add_test(clf_ceiling_test
  SOURCES clf_ceiling_test.cc
  LIBS bopeval_model_runner bopeval_synth bopeval_eval bopeval_dataset fmt::fmt)

# MRC-Net training samples (model_runner/mrcnet/training_samples.h) on a small synthetic
# train_pbr split.
bopeval_add_test(mrcnet_training_test
  SOURCES mrcnet/training_samples_test.cc
  LIBS bopeval_model_runner bopeval_synth bopeval_dataset TBB::tbb fmt::fmt)

# The trained regression fixture (tests/data/mrcnet_trained_fixture) through the binary: its AR
# on the held-out synth test set, and `compare` failing when the preprocessing is broken.
bopeval_add_test(mrcnet_trained_test
  SOURCES mrcnet/mrcnet_trained_test.cc
  LIBS bopeval_dataset fmt::fmt)
add_dependencies(mrcnet_trained_test bopeval)

# The training script and the export of its checkpoints (model_runner/mrcnet/train,
# model_runner/mrcnet/export; Debian's python3-torch and python3-onnx, installed by .ci/setup):
# training forward against inference forward, the correlation's backward, determinism, exact
# resume, the on-the-fly loader against the samples cache, bad input.
if(TARGET bopeval_python)
  set(_train_out ${CMAKE_CURRENT_BINARY_DIR}/train_mrcnet_out)
  add_test(NAME train_mrcnet
           COMMAND ${Python3_EXECUTABLE} -m unittest discover -s
                   ${CMAKE_CURRENT_SOURCE_DIR}/mrcnet -p "train_mrcnet_test.py" -v)
  set_tests_properties(train_mrcnet PROPERTIES
    ENVIRONMENT "PYTHONPATH=$<TARGET_FILE_DIR:bopeval_python>;BOPEVAL_BINARY=$<TARGET_FILE:bopeval>;BOPEVAL_TEST_OUT=${_train_out}"
    TIMEOUT 900)
endif()
