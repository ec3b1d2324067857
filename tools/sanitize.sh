#!/usr/bin/env bash
# The sanitizer job, run by tools/test.sh (README command (2)) and alone: `bash tools/sanitize.sh`.
#
# Configures the workspace a second time, in build-asan/ (devel space build-asan/devel, -DKT_SANITIZE=ON: every
# translation unit with AddressSanitizer + UndefinedBehaviorSanitizer at -O1, -fno-sanitize-recover=all), builds only
# the gtests of the ROS-free libraries (the Cosserat model, the command-line tools, the inverse runtime, the PNG image,
# the waypoint and tendon-sequence parsers; not the libtorch trainer, not the ROS nodes) and the fuzz drivers of
# test/fuzz/, and runs them with ctest. Any sanitizer finding (leaks included) fails its test. The results are JUnit
# XML under build-asan/test_results/ and build-asan/ctest-junit.xml, which tools/test.sh counts with the others.
#
# Options: --no-count (tools/test.sh counts the results itself). Environment: KT_JOBS (default 2) build jobs,
# KT_TEST_TIMEOUT (default 900) seconds per test.
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build="$repo/build-asan"
export PATH="/usr/bin:$PATH"
count=1
if [ "${1:-}" = --no-count ]; then
  count=0
fi

# test_kt_inverse_no_allocation is left out: it replaces malloc, which ASan's allocator must own.
gtests=(test_cosserat_model test_output_file test_forward_cli test_dataset test_kt_inverse_weights test_kt_inverse_runtime
  test_png_image test_kt_inverse_refiner test_kt_inverse_closed_loop test_kt_ik test_kt_evaluate test_tendon_sequence
  test_waypoints test_kt_weights_info test_limb_file test_limb_state_assembler)
regex="^(fuzz_.*|_ctest_.*_gtest_($(IFS='|'; echo "${gtests[*]}")))\$"

start=$SECONDS
# Results of an earlier run must not count, even when this one fails before running anything.
rm -rf "$build/test_results" "$build/fuzz_findings" "$build/ctest-junit.xml"
if [ ! -f "$build/Makefile" ]; then
  # Build type "Sanitize" has no flags of its own: the -O1 -g of KT_SANITIZE are the optimisation.
  mkdir -p "$build"
  cmake -S "$repo" -B "$build" -DCMAKE_BUILD_TYPE=Sanitize -DKT_SANITIZE=ON \
    -DPYTHON_EXECUTABLE=/usr/bin/python3 -DCATKIN_DEVEL_PREFIX="$build/devel" >"$build/configure.log" 2>&1 ||
    { cat "$build/configure.log" >&2; exit 1; }
fi
# make -k: a target that does not build only fails its own test (ctest finds no executable), not the others.
cmake --build "$build" -j "${KT_JOBS:-2}" --target "${gtests[@]}" kt_fuzz_targets -- -k ||
  echo "sanitize.sh: some targets did not build (their tests fail below)" >&2
built=$SECONDS

# Every finding aborts (-fno-sanitize-recover=all makes UBSan's fatal too) with a stack trace; leaks are findings.
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:strict_string_checks=1:check_initialization_order=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1}"
ctest --test-dir "$build" -R "$regex" --output-on-failure --timeout "${KT_TEST_TIMEOUT:-900}" \
  --output-junit "$build/ctest-junit.xml" || true
echo "sanitize.sh: configure + build $((built - start)) s, tests and fuzz runs $((SECONDS - built)) s"

if [ "$count" = 1 ]; then
  /usr/bin/python3 "$repo/tools/count_test_results.py" --results "$build/test_results" "$build/ctest-junit.xml"
fi
