# libFuzzer (clang only): the experiment loader and sampler, with ASan + UBSan. The sources are
# the library's own lists (compiled again here with the fuzzer's instrumentation).
list(TRANSFORM VSROBUST_LOOP_SOURCES PREPEND ${PROJECT_SOURCE_DIR}/ OUTPUT_VARIABLE fuzz_loop_sources)
list(TRANSFORM VSROBUST_EXPERIMENT_SOURCES PREPEND ${PROJECT_SOURCE_DIR}/ OUTPUT_VARIABLE fuzz_experiment_sources)
add_executable(vsrobust_fuzz_experiment fuzz_experiment.cpp ${fuzz_experiment_sources} ${fuzz_loop_sources}
                                        $<TARGET_OBJECTS:vsrobust_msun>)
target_include_directories(vsrobust_fuzz_experiment PRIVATE ${PROJECT_SOURCE_DIR}/include)
target_include_directories(vsrobust_fuzz_experiment SYSTEM PRIVATE ${RANDOM123_INCLUDE_DIR})
target_link_libraries(vsrobust_fuzz_experiment PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json Boost::headers)
# -gline-tables-only: the line numbers of a finding's stack trace, at a fraction of -g's compile time.
target_compile_options(vsrobust_fuzz_experiment PRIVATE -fsanitize=fuzzer,address,undefined -gline-tables-only -O1)
target_link_options(vsrobust_fuzz_experiment PRIVATE -fsanitize=fuzzer,address,undefined)

# The results reader (issue 28): the library as a whole, instrumented in this build directory
# (which builds nothing but the fuzzers), HDF5 itself as installed (not instrumented).
add_executable(vsrobust_fuzz_results fuzz_results.cpp)
target_link_libraries(vsrobust_fuzz_results PRIVATE vsrobust_core)
target_compile_options(vsrobust_core PRIVATE -fsanitize=fuzzer-no-link,address,undefined -g)
target_compile_options(vsrobust_fuzz_results PRIVATE -fsanitize=fuzzer,address,undefined -g -O1)
target_link_options(vsrobust_fuzz_results PRIVATE -fsanitize=fuzzer,address,undefined)
# (whatever links the instrumented library, the CLI that writes the seed file included)
target_link_options(vsrobust_core INTERFACE -fsanitize=address,undefined)
