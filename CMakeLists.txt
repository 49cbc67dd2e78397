cmake_minimum_required(VERSION 3.22)
project(bopeval VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
add_compile_options(-Wall -Wextra)

option(BOPEVAL_BUILD_TESTS "Build the unit and parity tests" ON)
# The benchmarks (bench/README.md). .ci/test leaves them out: about 50 s of its 2-core build.
option(BOPEVAL_BUILD_BENCH "Build the benchmarks in bench/" ON)
# A sanitizer build (clang): every target with ASan + UBSan (float-cast-overflow included,
# no recovery: the first report fails the run), and the readers' libFuzzer harness
# (tests/dataset/fuzz_readers.cc). tests/run_sanitizers.sh configures, builds and runs it (the
# suite, then tests/dataset/run_fuzz.sh); .ci/test runs it on the readers' folders.
option(BOPEVAL_FUZZ "Build with ASan+UBSan and the libFuzzer harness (clang)" OFF)
if(BOPEVAL_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "BOPEVAL_FUZZ needs clang: -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=address,undefined,float-cast-overflow
                      -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined,float-cast-overflow)
endif()
option(BOPEVAL_WITH_PYTHON
       "Build the Python module (python/) when Debian's pybind11-dev, python3-dev and python3-numpy are found"
       ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(embree 3 REQUIRED)
# Debian's per-module OpenCV packages (libopencv-core-dev, ...) ship no CMake
# config (only the libopencv-dev meta package does, with every module), so
# the modules are found directly.
find_path(OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
foreach(module core imgproc imgcodecs dnn)
  find_library(OPENCV_${module}_LIBRARY opencv_${module} REQUIRED)
  add_library(opencv::${module} UNKNOWN IMPORTED)
  set_target_properties(opencv::${module} PROPERTIES IMPORTED_LOCATION ${OPENCV_${module}_LIBRARY}
                        INTERFACE_INCLUDE_DIRECTORIES ${OPENCV_INCLUDE_DIR})
endforeach()
find_path(NANOFLANN_INCLUDE_DIR nanoflann.hpp REQUIRED)

# Every library includes from the project root: #include "dataset/model.h".
set(BOPEVAL_ROOT ${CMAKE_CURRENT_SOURCE_DIR})
add_compile_definitions(BOPEVAL_VERSION="${PROJECT_VERSION}")

# Bottom to top; a folder includes only from the folders above it in this list.
add_subdirectory(core)
add_subdirectory(dataset)
add_subdirectory(symmetry)
add_subdirectory(render)
add_subdirectory(metrics)
add_subdirectory(annotate)
add_subdirectory(synth)
add_subdirectory(eval)
add_subdirectory(reports)
add_subdirectory(model_runner)
add_subdirectory(ablation)
add_subdirectory(cli)
if(BOPEVAL_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# The Python module sits on top: it may use any library, nothing uses it.
set(BOPEVAL_PYTHON_BUILT OFF)
if(BOPEVAL_WITH_PYTHON AND BOPEVAL_FUZZ)
  # A sanitized extension cannot be loaded into the unsanitized python3.
  message(STATUS "bopeval: Python module NOT built in a BOPEVAL_FUZZ (sanitizer) build")
elseif(BOPEVAL_WITH_PYTHON)
  # Debian's interpreter, not a pyenv/virtualenv shim found first on PATH (those lack Debian's
  # numpy); -DPython3_EXECUTABLE=... picks another.
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 COMPONENTS Interpreter Development.Module NumPy)
  if(Python3_FOUND)
    find_package(pybind11 2.6 CONFIG QUIET)
  endif()
  if(Python3_FOUND AND pybind11_FOUND)
    add_subdirectory(python)
    set(BOPEVAL_PYTHON_BUILT ON)
    message(STATUS "bopeval: building the Python module (${Python3_EXECUTABLE}, pybind11 "
                   "${pybind11_VERSION}); its tests run in ctest as python_module")
  else()
    message(STATUS "bopeval: Python module NOT built and its tests not registered: needs "
                   "pybind11-dev, python3-dev and python3-numpy (bash .ci/setup installs them)")
  endif()
endif()

if(BOPEVAL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
