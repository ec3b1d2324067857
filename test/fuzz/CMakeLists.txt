# The fuzz runs (tools/sanitize.sh; only in a -DKT_SANITIZE=ON build). One executable per target over
# the deterministic mutation driver (fuzz_driver.hpp), each a plain ctest test: the seeds of corpus/<target>/ and a
# fixed number of mutations from a fixed seed; any finding fails it. The iteration counts keep each run under a
# minute, about three together (docs/sanitizers_and_fuzzing.md).
add_library(kt_fuzz_driver STATIC fuzz_driver.cpp)
target_compile_features(kt_fuzz_driver PUBLIC cxx_std_17)
target_compile_options(kt_fuzz_driver PUBLIC -Wall -Wextra)

add_custom_target(kt_fuzz_targets)
# Memory bounds of one input: a single block above 64 MiB is an ASan error (allocator_may_return_null=0 makes it a
# report, not a nullptr), and the driver's --max-alloc-mb bounds the total an input allocates.
# UBSan reports through abort() so that the driver can name the input (fuzz_driver.hpp).
set(kt_fuzz_sanitizer_options
    "ASAN_OPTIONS=allocator_may_return_null=0:max_allocation_size_mb=64:hard_rss_limit_mb=2048:detect_leaks=1"
    "UBSAN_OPTIONS=print_stacktrace=1:abort_on_error=1")
function(kt_add_fuzz_target name iterations)
  add_executable(fuzz_${name} EXCLUDE_FROM_ALL fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} kt_fuzz_driver ${ARGN})
  add_dependencies(kt_fuzz_targets fuzz_${name})
  add_test(NAME fuzz_${name}
           COMMAND fuzz_${name} --corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name} --iterations ${iterations}
                   --seed 1 --timeout-ms 5000 --max-alloc-mb 64 --findings ${CMAKE_BINARY_DIR}/fuzz_findings)
  set_tests_properties(fuzz_${name} PROPERTIES ENVIRONMENT "${kt_fuzz_sanitizer_options}")
endfunction()

kt_add_fuzz_target(weights_file 30000 kt_inverse_runtime)
kt_add_fuzz_target(waypoints 300000 kt_waypoints)
kt_add_fuzz_target(tendon_sequence 100000 kt_tendon_sequence)
kt_add_fuzz_target(tool_lines 200000 kt_cli_tools kt_ik_tools)
kt_add_fuzz_target(tool_flags 200000 kt_cli_tools kt_ik_tools)
kt_add_fuzz_target(limb_file 30000 kt_limb_file)
kt_add_fuzz_target(calibration_csv 100000 kt_calibration)
kt_add_fuzz_target(dataset_file 5000 kt_dataset_hdf5)
# libhdf5 1.10 asks malloc for sizes read from a damaged file before checking them against the file's end (a local
# heap of 8 EiB) and leaks small blocks on some error paths: for this target malloc returns NULL above 64 MiB, as such
# a request fails (or only reserves address space) outside the sanitizer too, and libhdf5 reports the error; its
# leaks are suppressed. A C++ allocation above 64 MiB (operator new) and a leak of the reader stay findings.
set_tests_properties(fuzz_dataset_file PROPERTIES ENVIRONMENT
  "ASAN_OPTIONS=allocator_may_return_null=1:max_allocation_size_mb=64:hard_rss_limit_mb=2048:detect_leaks=1;LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan_libhdf5.supp;UBSAN_OPTIONS=print_stacktrace=1:abort_on_error=1")
kt_add_fuzz_target(bag_readers 3000 kt_calibration_bag kt_session_bag)
