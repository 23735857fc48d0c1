# Google Benchmark of the hot kernels (kernels_bench.cpp). Built with the tests so CI keeps it
# compiling; it is a benchmark, not a test, so ctest does not run it.
add_executable(kernels_bench kernels_bench.cpp)
target_link_libraries(kernels_bench PRIVATE changemon_detection changemon_mapping
                                            benchmark::benchmark changemon_warnings)

# How far the pass registration leaves later passes from the simulator's true poses
# (registration_bench.cpp): prints figures, no assertions.
add_executable(registration_bench registration_bench.cpp)
target_link_libraries(registration_bench PRIVATE changemon_detection changemon_mapping
                                                 changemon_warnings)
