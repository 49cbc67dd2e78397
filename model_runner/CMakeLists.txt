# Pose-estimation runners (`bopeval run`): the runner/plugin API, detections, the csv and
# command runners and MRC-Net through OpenCV dnn.
add_library(bopeval_model_runner
  so3_grid.cc site.cc crop.cc rotation6d.cc shaded_render.cc detections.cc driver.cc
  csv_runner.cc registry.cc mrcnet_model.cc mrcnet_runner.cc)
target_include_directories(bopeval_model_runner PUBLIC ${BOPEVAL_ROOT})
target_link_libraries(bopeval_model_runner
  PUBLIC bopeval_dataset bopeval_render
  PRIVATE opencv::dnn opencv::imgproc opencv::imgcodecs opencv::core fmt::fmt TBB::tbb
          ${CMAKE_DL_LIBS})
