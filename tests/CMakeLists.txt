# Every tests/*_test.cpp is one GoogleTest executable linking the project's libraries;
# ctest discovers its cases. Tests that need the binaries get their paths as definitions.
find_package(GTest REQUIRED)
include(GoogleTest)

file(GLOB TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(test_source ${TEST_SOURCES})
  get_filename_component(test_name ${test_source} NAME_WE)
  add_executable(${test_name} ${test_source})
  target_link_libraries(${test_name} PRIVATE changemon_daemon GTest::gtest GTest::gtest_main
                                             changemon_warnings)
  target_compile_definitions(${test_name} PRIVATE
    CHANGEMON_BIN="$<TARGET_FILE:changemon>" CHANGEMOND_BIN="$<TARGET_FILE:changemond>"
    CHANGEMON_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(${test_name} changemon changemond)
  set(test_properties TIMEOUT 600)
  if(test_name STREQUAL "daemon_overload_test")
    # A minute of overload plus set-up, ~85 s: labelled long (ctest -LE long skips it).
    set(test_properties TIMEOUT 150 LABELS long)
  endif()
  gtest_discover_tests(${test_name} DISCOVERY_TIMEOUT 60 PROPERTIES ${test_properties})
endforeach()

# Kernel micro-benchmarks (tests/bench), when Google Benchmark is installed.
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_subdirectory(bench)
endif()

# Fuzz targets: deterministic smoke drivers in ctest with any compiler; libFuzzer builds with
# -DCHANGEMON_FUZZ=ON and clang (tests/fuzz/CMakeLists.txt).
add_subdirectory(fuzz)
