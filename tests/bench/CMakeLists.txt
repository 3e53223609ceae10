# Google Benchmark programs (Debian's libbenchmark-dev 1.7); built by the normal build when
# Google Benchmark is found (VSROBUST_BUILD_BENCH=AUTO, the default; ON requires it, OFF
# leaves them out), never registered with ctest. Run, e.g.:
#   <build>/tests/bench/vsrobust_bench --benchmark_min_time=0.5
add_executable(vsrobust_bench bench_loop.cpp)
if(TARGET vsrobust_lanes_avx2)
  # bench_lanes.cpp: the lane-wise code (src/loop/lanes*.hpp) as the library compiles its own (its
  # AVX2 entry points are in the library)
  target_sources(vsrobust_bench PRIVATE bench_lanes.cpp bench_peak.cpp)
  set_source_files_properties(bench_lanes.cpp bench_peak.cpp PROPERTIES COMPILE_OPTIONS
                              "-fno-math-errno;-Wno-psabi")
endif()
target_link_libraries(vsrobust_bench PRIVATE vsrobust_core benchmark::benchmark vsrobust_warnings)
target_include_directories(vsrobust_bench PRIVATE ${PROJECT_SOURCE_DIR}/src)

# A fixed workload (one paper-1 run) for instruction-count profiles: see profile_step.cpp.
add_executable(vsrobust_profile profile_step.cpp)
target_link_libraries(vsrobust_profile PRIVATE vsrobust_core vsrobust_warnings)
