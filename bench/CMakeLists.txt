find_package(benchmark REQUIRED)
add_executable(blendtile_bench core_bench.cc)
target_link_libraries(blendtile_bench PRIVATE blendtile_core benchmark::benchmark)
