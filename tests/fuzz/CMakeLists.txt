# libFuzzer (clang only), with ASan + UBSan: the experiment loader and sampler, and the results
# reader. The sources are the library's own lists, compiled again here with the fuzzer's
# instrumentation, once: the loop and the experiment loader are shared by both fuzzers.
# -gline-tables-only: the line numbers of a finding's stack trace, at a fraction of -g's compile
# time; -O1 as the sanitizers recommend.
set(fuzz_flags -fsanitize=fuzzer-no-link,address,undefined -gline-tables-only -O1)
list(TRANSFORM VSROBUST_LOOP_SOURCES PREPEND ${PROJECT_SOURCE_DIR}/ OUTPUT_VARIABLE fuzz_loop_sources)
list(TRANSFORM VSROBUST_EXPERIMENT_SOURCES PREPEND ${PROJECT_SOURCE_DIR}/ OUTPUT_VARIABLE fuzz_experiment_sources)
function(fuzz_objects target)
  add_library(${target} OBJECT ${ARGN})
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/src)
  target_include_directories(${target} SYSTEM PRIVATE ${RANDOM123_INCLUDE_DIR})
  target_link_libraries(${target} PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json Boost::headers
                                          OpenMP::OpenMP_CXX HDF5::HDF5 yaml-cpp vsrobust_render_deps)
  target_compile_options(${target} PRIVATE ${fuzz_flags} -fno-math-errno)
endfunction()
fuzz_objects(vsrobust_fuzz_loop ${fuzz_experiment_sources} ${fuzz_loop_sources})

# The experiment loader and the sampler (with its sampled parameters' table) on the loop alone:
# no results layer, no HDF5.
add_executable(vsrobust_fuzz_experiment fuzz_experiment.cpp $<TARGET_OBJECTS:vsrobust_fuzz_loop>
                                        $<TARGET_OBJECTS:vsrobust_msun> $<TARGET_OBJECTS:vsrobust_eigenvalues>)
target_include_directories(vsrobust_fuzz_experiment PRIVATE ${PROJECT_SOURCE_DIR}/include)
target_include_directories(vsrobust_fuzz_experiment SYSTEM PRIVATE ${RANDOM123_INCLUDE_DIR})
target_link_libraries(vsrobust_fuzz_experiment PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json
                                                       Boost::headers OpenMP::OpenMP_CXX
                                                       yaml-cpp vsrobust_render_deps)
target_compile_options(vsrobust_fuzz_experiment PRIVATE -fsanitize=fuzzer,address,undefined -gline-tables-only -O1)
target_link_options(vsrobust_fuzz_experiment PRIVATE -fsanitize=fuzzer,address,undefined)

# The results reader (issue 28): what it needs of the library on top of the loop (the column
# table of trial.cpp pulls in the sweep's trials), the writer for the seed, and the contained
# reading of the command line (results_contained.cpp), through which the fuzzer reads. HDF5 itself as
# installed (not instrumented). simulate_lanes.cpp without the AVX2 lanes (two-lane code).
set(fuzz_results_sources src/theory/local_stability.cpp src/maths/stats.cpp src/theory/boundary.cpp src/experiment/trial.cpp
    src/results/h5.cpp src/results/path_lock.cpp src/results/results_schema.cpp src/results/results_hash.cpp src/results/results_storage.cpp
    src/results/results_validate.cpp src/results/results_writer.cpp src/results/results_reader.cpp src/results/results_contained.cpp
    src/sweep/sweep.cpp
    src/loop/simulate_lanes.cpp)
list(TRANSFORM fuzz_results_sources PREPEND ${PROJECT_SOURCE_DIR}/)
fuzz_objects(vsrobust_fuzz_reader ${fuzz_results_sources} ${CMAKE_BINARY_DIR}/version.cpp)
set_property(SOURCE ${PROJECT_SOURCE_DIR}/src/loop/simulate_lanes.cpp APPEND PROPERTY COMPILE_OPTIONS -Wno-psabi)
foreach(target vsrobust_fuzz_results vsrobust_fuzz_seed)
  if(target STREQUAL vsrobust_fuzz_results)
    add_executable(${target} fuzz_results.cpp)
    set(link_flags -fsanitize=fuzzer,address,undefined)
  else()
    add_executable(${target} fuzz_seed.cpp)
    set(link_flags -fsanitize=address,undefined)
  endif()
  target_sources(${target} PRIVATE $<TARGET_OBJECTS:vsrobust_fuzz_reader>
                                   $<TARGET_OBJECTS:vsrobust_fuzz_loop> $<TARGET_OBJECTS:vsrobust_msun> $<TARGET_OBJECTS:vsrobust_eigenvalues>)
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(${target} PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX
                                          HDF5::HDF5 yaml-cpp vsrobust_render_deps)
  target_compile_options(${target} PRIVATE ${link_flags} -gline-tables-only -O1)
  target_link_options(${target} PRIVATE ${link_flags})
endforeach()
# The harness reads the coverage counters' section by its linker-made bounds: it must not hold
# counters of its own (a reference to the bounds from an instrumented file hides every module's
# counters from libFuzzer: "Loaded 1 modules" is then missing and the fuzzer runs blind).
set_source_files_properties(fuzz_results.cpp PROPERTIES COMPILE_OPTIONS
  -fno-sanitize-coverage=inline-8bit-counters,indirect-calls,trace-cmp,pc-table)
