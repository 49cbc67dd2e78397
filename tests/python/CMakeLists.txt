# tests/python tests python/ (the module) with Debian's python3 -m unittest: against the CLI
# (`bopeval eval`, `bop24`, `paper`, `errors`) on the golden case, and MrcNetSampler /
# model_runner/mrcnet/train/bop_samples.py against `bopeval mrcnet-samples` on a synth
# train_pbr split (its torch part skips without python3-torch). Outputs go to the build folder.
set(_out ${CMAKE_CURRENT_BINARY_DIR}/python_module_out)
add_test(NAME python_module
         COMMAND ${Python3_EXECUTABLE} -m unittest discover -s ${CMAKE_CURRENT_SOURCE_DIR}
                 -p "*_test.py" -v)
set_tests_properties(python_module PROPERTIES
  ENVIRONMENT "PYTHONPATH=$<TARGET_FILE_DIR:bopeval_python>;BOPEVAL_BINARY=$<TARGET_FILE:bopeval>;BOPEVAL_TEST_DATA=${BOPEVAL_TEST_DATA};BOPEVAL_TEST_OUT=${_out}"
  TIMEOUT 600)
