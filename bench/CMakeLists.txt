# Benchmarks (Google Benchmark): whole-frame timings of the renderers. Run with `make bench`.
find_package(benchmark REQUIRED)
add_executable(shade_bench bench_raster.cpp bench_trace.cpp bench_path.cpp)
target_link_libraries(shade_bench PRIVATE shade::shade benchmark::benchmark_main)
target_compile_definitions(shade_bench PRIVATE SHADE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
