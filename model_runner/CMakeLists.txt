# Pose-estimation runners (`bopeval run`): the runner/plugin API, detections, the csv and
# command runners, MRC-Net through OpenCV dnn and its classification ceiling (clf-ceiling).
# Two libraries: bopeval_mrcnet_core, MRC-Net's crops, grid, labels, renders and training
# samples (no OpenCV: the Python module links it for bopeval.MrcNetSampler), and
# bopeval_model_runner on top of it: the API, registry, csv/command/clf-ceiling runners and
# driver here, the MRC-Net runner in mrcnet/ (its export script in mrcnet/export/).
add_library(bopeval_mrcnet_core
  mrcnet/crop.cc mrcnet/rotation_labels.cc mrcnet/shaded_render.cc mrcnet/site.cc
  mrcnet/so3_grid.cc mrcnet/training_samples.cc)
target_include_directories(bopeval_mrcnet_core PUBLIC ${BOPEVAL_ROOT})
target_link_libraries(bopeval_mrcnet_core
  PUBLIC bopeval_dataset bopeval_symmetry bopeval_render
  PRIVATE fmt::fmt TBB::tbb)

add_library(bopeval_model_runner
  csv_runner.cc driver.cc registry.cc runner_options.cc clf_ceiling_runner.cc
  mrcnet/mrcnet_model.cc mrcnet/mrcnet_runner.cc mrcnet/rotation6d.cc)
target_include_directories(bopeval_model_runner PUBLIC ${BOPEVAL_ROOT})
target_link_libraries(bopeval_model_runner
  PUBLIC bopeval_mrcnet_core bopeval_eval bopeval_dataset bopeval_symmetry bopeval_render
  PRIVATE opencv::dnn opencv::imgproc opencv::core fmt::fmt TBB::tbb
          ${CMAKE_DL_LIBS})

# Optional libtorch backend (`--option backend=torch`, TorchScript traces written by
# export_mrcnet.py --torchscript). Off by default; CI builds without it.
option(BOPEVAL_WITH_TORCH "libtorch backend for the MRC-Net runner" OFF)
set(BOPEVAL_HAVE_TORCH OFF)
if(BOPEVAL_WITH_TORCH)
  # Debian's libtorch-dev: /usr/lib/<triplet>/cmake/Torch/TorchConfig.cmake.
  find_package(Torch QUIET)
  if(Torch_FOUND OR TORCH_FOUND)
    set(BOPEVAL_HAVE_TORCH ON)
    message(STATUS "MRC-Net runner: libtorch backend ON (${TORCH_INSTALL_PREFIX})")
    target_sources(bopeval_model_runner PRIVATE mrcnet/torch_backend.cc)
    target_compile_definitions(bopeval_model_runner PRIVATE BOPEVAL_HAVE_TORCH=1)
    target_link_libraries(bopeval_model_runner PRIVATE ${TORCH_LIBRARIES})
  else()
    message(WARNING "BOPEVAL_WITH_TORCH is ON but libtorch was not found: the MRC-Net runner "
                    "is built without the torch backend (apt-get install libtorch-dev)")
  endif()
endif()
set(BOPEVAL_HAVE_TORCH ${BOPEVAL_HAVE_TORCH} PARENT_SCOPE)
