# Google Benchmark of the hot kernels (kernels_bench.cpp). Built with the tests so CI keeps it
# compiling; it is a benchmark, not a test, so ctest does not run it.
add_executable(kernels_bench kernels_bench.cpp)
target_link_libraries(kernels_bench PRIVATE changemon_detection changemon_mapping
                                            benchmark::benchmark changemon_warnings)
