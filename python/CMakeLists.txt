# The Python module `bopeval` (pybind11): the pose errors, the BOP'19 / BOP'24 / paper
# protocols and MRC-Net's training samples (bopeval_mrcnet_core) in-process
# (python/README.md). Built into <build>/python/ (PYTHONPATH), installed into
# BOPEVAL_PYTHON_INSTALL_DIR (Debian's dist-packages).
# The static libraries it links go into a shared object: position-independent code (the CLI
# links the same objects).
set(_bopeval_py_libs bopeval_core bopeval_dataset bopeval_symmetry bopeval_render bopeval_metrics
    bopeval_eval bopeval_mrcnet_core)
set_target_properties(${_bopeval_py_libs} PROPERTIES POSITION_INDEPENDENT_CODE ON)
# NO_EXTRAS: no LTO (a serial LTRANS warning, a slower link on CI) and no strip.
pybind11_add_module(bopeval_python NO_EXTRAS bopeval_module.cc)
set_target_properties(bopeval_python PROPERTIES OUTPUT_NAME bopeval
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
target_include_directories(bopeval_python PRIVATE ${BOPEVAL_ROOT})
target_link_libraries(bopeval_python PRIVATE ${_bopeval_py_libs} TBB::tbb)

# Debian's python3 reads /usr/lib/python3/dist-packages and /usr/local/lib/python3.X/dist-packages.
if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(_bopeval_py_dir lib/python3/dist-packages)
else()
  set(_bopeval_py_dir lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages)
endif()
set(BOPEVAL_PYTHON_INSTALL_DIR ${_bopeval_py_dir} CACHE STRING
    "Where `cmake --install` puts the Python module (relative to CMAKE_INSTALL_PREFIX or absolute)")
install(TARGETS bopeval_python LIBRARY DESTINATION ${BOPEVAL_PYTHON_INSTALL_DIR})
