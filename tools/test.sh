#!/usr/bin/env bash
# README command (2): runs every test of the workspace.
#
# Installs what is missing (tools/setup.sh), builds (tools/build.sh) including the test targets, runs every test
# registered with ctest -- catkin gtests, rostests, Python unittests and plain add_test()s -- and counts the results
# from ctest's JUnit file, one per ctest test (tools/count_test_results.py; a catkin test that left no result fails its
# ctest test), with catkin's reader listing the result files that failed. Ends with the line `N passed, N failed`;
# exits non-zero on any failure.
#
# Environment: KT_TEST_JOBS (default 1) tests run at once; KT_TEST_TIMEOUT (default 900) seconds per test;
# KT_TEST_REGEX, when set, runs only the ctest tests whose name matches (ctest -R); KT_SANITIZE=0 skips the sanitizer
# build and fuzz runs (tools/sanitize.sh, build-asan/), which otherwise run after the tests and count with them
# (they are skipped when KT_TEST_REGEX is set too). KT_ISOLATED=0 skips the isolated per-package build and the run
# from its install space (tools/isolated_build.sh --run, build-isolated/), which otherwise run after the tests and
# count as the testcases of build/test_results/kt_soft_limb/isolated_install.xml (skipped with KT_TEST_REGEX too).
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build="$repo/build"
export PATH="/usr/bin:$PATH"

bash "$repo/tools/setup.sh"
# Test executables are EXCLUDE_FROM_ALL in catkin: the `tests` target builds them.
bash "$repo/tools/build.sh" --target all tests

# Results of an earlier run must not count: clear them (catkin writes the XML under build/test_results/<package>/).
results="$build/test_results"
rm -rf "$results" "$build/ctest-junit.xml"
mkdir -p "$results"
# ROS logs of the rostests stay in the build folder, not in ~/.ros.
export ROS_HOME="$build/ros_home"
# Every test node talks to a master on this machine. ROS nodes advertise themselves under the host name, which a
# fresh machine or container does not always resolve ("Unable to contact my own server"): use localhost.
if [ -z "${ROS_IP:-}" ]; then
  export ROS_HOSTNAME="${ROS_HOSTNAME:-localhost}"
fi

ctest_args=(--test-dir "$build" --output-on-failure --timeout "${KT_TEST_TIMEOUT:-900}" -j "${KT_TEST_JOBS:-1}"
  --output-junit "$build/ctest-junit.xml")
if [ -n "${KT_TEST_REGEX:-}" ]; then
  ctest_args+=(-R "$KT_TEST_REGEX")
fi
# ctest's verdict is only one input of the count below, which decides the exit status.
ctest "${ctest_args[@]}" || true

# What ctest ran (its -R selection only), and each testcase of the other runs' JUnit files.
junit_files=("$build/ctest-junit.xml")
count_args=(--results "$results")
if [ -z "${KT_TEST_REGEX:-}" ] && [ "${KT_ISOLATED:-1}" != 0 ]; then
  # Its failures are the testcases' of its JUnit file, not its exit status.
  bash "$repo/tools/isolated_build.sh" --run --junit "$results/kt_soft_limb/isolated_install.xml" || true
  junit_files+=("$results/kt_soft_limb/isolated_install.xml")
fi
if [ -z "${KT_TEST_REGEX:-}" ] && [ "${KT_SANITIZE:-1}" != 0 ]; then
  # Its failures (a build that fails included: no results) are counted here, not by its exit status.
  bash "$repo/tools/sanitize.sh" --no-count || true
  junit_files+=("$repo/build-asan/ctest-junit.xml")
  count_args+=(--results "$repo/build-asan/test_results")
fi
/usr/bin/python3 "$repo/tools/count_test_results.py" "${count_args[@]}" "${junit_files[@]}"
