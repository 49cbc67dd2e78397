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

# The ablation driver (`bopeval ablate`): runs, scores and reports variants. A library of its
# own so that bopeval_model_runner depends on neither the evaluation nor the reports.
add_library(bopeval_ablation ablation.cc)
target_include_directories(bopeval_ablation PUBLIC ${BOPEVAL_ROOT})
target_link_libraries(bopeval_ablation
  PUBLIC bopeval_model_runner bopeval_eval bopeval_reports bopeval_dataset
  PRIVATE fmt::fmt)
