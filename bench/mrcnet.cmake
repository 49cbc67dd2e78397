# MRC-Net runner benchmark (include()d from bench/CMakeLists.txt).
add_executable(bench_mrcnet ${CMAKE_CURRENT_LIST_DIR}/bench_mrcnet.cc)
target_link_libraries(bench_mrcnet PRIVATE bopeval_model_runner bopeval_dataset CLI11::CLI11
                                           fmt::fmt)
get_filename_component(_bopeval_mrcnet_root ${CMAKE_CURRENT_LIST_DIR}/.. ABSOLUTE)
target_compile_definitions(bench_mrcnet PRIVATE BOPEVAL_SOURCE_DIR="${_bopeval_mrcnet_root}")
