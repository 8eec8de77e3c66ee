find_package(benchmark QUIET)
if(NOT benchmark_FOUND)
  message(FATAL_ERROR "Google Benchmark is missing: apt-get install libbenchmark-dev "
                      "(or scripts/install-deps.sh; -DBLENDTILE_BUILD_BENCH=OFF builds without the benchmarks)")
endif()
add_executable(blendtile_bench core_bench.cc deflate_bench.cc shade_bench.cc splat_bench.cc
  stochastic_bench.cc)
# deflate_bench.cc measures the deflater inside the I/O library (io/src) beside libdeflate's;
# stochastic_bench.cc quantizes as its PNG encoder does.
target_include_directories(blendtile_bench PRIVATE ${PROJECT_SOURCE_DIR}/io/src)
target_link_libraries(blendtile_bench PRIVATE blendtile_io benchmark::benchmark
  PkgConfig::libdeflate ZLIB::ZLIB)
# libnoise (Debian's libnoise-dev, installed by `scripts/install-deps.sh --bench`) is what the
# Perlin benchmark is measured beside; without it that one comparison is left out.
find_library(LIBNOISE_LIBRARY noise)
find_path(LIBNOISE_INCLUDE_DIR libnoise/noise.h)
if(LIBNOISE_LIBRARY AND LIBNOISE_INCLUDE_DIR)
  target_compile_definitions(blendtile_bench PRIVATE BLENDTILE_HAVE_LIBNOISE)
  target_include_directories(blendtile_bench PRIVATE ${LIBNOISE_INCLUDE_DIR})
  target_link_libraries(blendtile_bench PRIVATE ${LIBNOISE_LIBRARY})
endif()

add_executable(blendtile_server_bench server_bench.cc)
target_link_libraries(blendtile_server_bench PRIVATE blendtile_server benchmark::benchmark)

add_executable(blendtile_httplib_floor httplib_floor.cc)
target_link_libraries(blendtile_httplib_floor PRIVATE PkgConfig::httplib Threads::Threads)
