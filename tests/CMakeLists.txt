find_package(GTest REQUIRED)
include(GoogleTest)

# Test data: tests/data (committed, from ../shared; see tests/data/SOURCES.md).
set(BOPEVAL_TEST_DATA ${CMAKE_CURRENT_SOURCE_DIR}/data)

# bopeval_add_test(NAME SOURCES... LIBS ...): one gtest binary per folder.
# Developers working on a test may configure with -DBOPEVAL_ALLOW_MISSING_TESTS=ON to skip
# tests whose sources are not written yet; CI leaves it OFF, so a missing file is an error.
option(BOPEVAL_ALLOW_MISSING_TESTS "Skip tests with missing sources (development only)" OFF)
function(bopeval_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  if(BOPEVAL_ALLOW_MISSING_TESTS)
    foreach(src ${T_SOURCES})
      if(NOT IS_ABSOLUTE ${src})
        set(src ${CMAKE_CURRENT_SOURCE_DIR}/${src})
      endif()
      if(NOT EXISTS ${src})
        message(WARNING "skipping ${name}: ${src} is missing")
        return()
      endif()
    endforeach()
  endif()
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gmock GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE BOPEVAL_TEST_DATA="${BOPEVAL_TEST_DATA}"
                                             BOPEVAL_BINARY="$<TARGET_FILE:bopeval>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(dataset)
add_subdirectory(symmetry)
add_subdirectory(metrics)
add_subdirectory(eval)
add_subdirectory(cli)
option(BOPEVAL_RENDER_TESTS "Build the renderer and VSD tests" ON)
if(BOPEVAL_RENDER_TESTS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/render/CMakeLists.txt)
  add_subdirectory(render)
endif()
add_subdirectory(paper)
add_subdirectory(reports)
add_subdirectory(synth)
add_subdirectory(model_runner)
add_subdirectory(ablation)
