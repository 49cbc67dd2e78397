find_package(GTest REQUIRED)
include(GoogleTest)

# Test data: tests/data (committed, from ../shared; see tests/data/SOURCES.md).
set(BOPEVAL_TEST_DATA ${CMAKE_CURRENT_SOURCE_DIR}/data)

# bopeval_add_test(NAME SOURCES... LIBS ...): one gtest binary.
function(bopeval_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gmock GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE BOPEVAL_TEST_DATA="${BOPEVAL_TEST_DATA}"
                                             BOPEVAL_BINARY="$<TARGET_FILE:bopeval>")
  # Label: the source folder under test (tests/<folder>/), e.g. ctest -L dataset.
  file(RELATIVE_PATH rel ${CMAKE_CURRENT_FUNCTION_LIST_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
  string(REGEX REPLACE "/.*" "" folder "${rel}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${folder})
endfunction()

# One folder per source folder (tests/<folder>/ tests <folder>/), bottom to top.
foreach(folder core dataset symmetry render metrics annotate synth eval reports model_runner
               ablation cli)
  add_subdirectory(${folder})
endforeach()

# The Python module's tests (python3 -m unittest), when the module is built.
if(BOPEVAL_PYTHON_BUILT)
  add_subdirectory(python)
endif()
# examples/ (shell scripts) on the engines they drive.
add_subdirectory(examples)
