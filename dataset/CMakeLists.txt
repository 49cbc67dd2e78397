# BOP I/O and validation: models, scene files, targets, results CSV, detections, images, JSON.
add_library(bopeval_dataset
  bop_dataset.cc bop_writers.cc coco.cc dataset_params.cc detections.cc image.cc json_io.cc
  image_codec.cc model.cc ply_reader.cc results_check.cc results_csv.cc scene.cc targets.cc)
target_include_directories(bopeval_dataset PUBLIC ${BOPEVAL_ROOT})
# libspng (Debian's libspng-dev) decodes the depth PNGs.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SPNG REQUIRED IMPORTED_TARGET GLOBAL spng)
# libdeflate (libdeflate-dev) inflates the common depth PNGs for VSD about twice as fast.
pkg_check_modules(DEFLATE REQUIRED IMPORTED_TARGET libdeflate)
# PNG writing (libpng, with OpenCV's settings: the same bytes), JPEG and TIFF reading: not
# OpenCV's imgcodecs, which loads ~120 shared libraries (GDAL, GDCM, ...) at every start.
find_package(PNG REQUIRED)
find_package(JPEG REQUIRED)
find_package(TIFF REQUIRED)
target_link_libraries(bopeval_dataset
  PUBLIC bopeval_core Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE fmt::fmt PkgConfig::SPNG PkgConfig::DEFLATE PNG::PNG JPEG::JPEG TIFF::TIFF)
