#!/usr/bin/python3
"""Counts a test run from JUnit files and ends with exactly `N passed, N failed`.

Usage: count_test_results.py [--results DIR]... JUNIT...

- JUNIT: ctest's --output-junit file (one testcase per ctest test that the run selected, so that `ctest -R` counts
  only what it ran) or another JUnit file (the isolated build's). Each testcase counts once: failed when it holds a
  <failure> or <error> or its ctest status is neither "run" nor "disabled" (failed, not run), skipped when disabled
  or skipped. A missing or unreadable file is one failure: its run or build stopped before it was written.
- DIR: a catkin test_results folder, read by catkin's own reader (catkin.test_results, as catkin_test_results does):
  its files with failures or errors are listed (their failures are their ctest tests'), and each file that ran no
  testcase is one failure more. A catkin test that left no result fails its ctest test: catkin's run_tests.py writes
  MISSING-<name>.xml in its place and exits 1.

Exit status: 0 when nothing failed and at least one testcase passed, 1 otherwise.
"""

import argparse
import os
import sys
import xml.etree.ElementTree as ET

from catkin.test_results import test_results2


def count_junit(path):
    """(passed, failed, skipped, names of the failed testcases) of one JUnit file."""
    try:
        cases = list(ET.parse(path).getroot().iter('testcase'))
    except (ET.ParseError, OSError) as e:
        return 0, 1, 0, ['%s: no results (%s)' % (path, e)]
    passed = failed = skipped = 0
    names = []
    for case in cases:
        status = case.get('status', 'run')
        if case.find('failure') is not None or case.find('error') is not None or status not in ('run', 'disabled'):
            failed += 1
            names.append(case.get('name', '?'))
        elif status == 'disabled' or case.find('skipped') is not None:
            skipped += 1
        else:
            passed += 1
    return passed, failed, skipped, names


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('junit', nargs='*', help="ctest's --output-junit file, or another JUnit file")
    parser.add_argument('--results', action='append', default=[], metavar='DIR', help='a catkin test_results folder')
    args = parser.parse_args(argv)

    passed = failed = skipped = 0
    for path in args.junit:
        p, f, s, names = count_junit(path)
        print('==== %s: %d passed, %d failed%s' % (path, p, f, ', %d skipped' % s if s else ''))
        for name in names:
            print('       failed: %s' % name)
        passed, failed, skipped = passed + p, failed + f, skipped + s
    for results_dir in args.results:
        if not os.path.isdir(results_dir):
            continue  # no catkin test ran there; ctest's file says what did
        print('==== result files in %s with failures, errors or no testcase' % results_dir)
        # Only whether a file has failures: catkin's totals count a gtest file's testcases twice (<testsuites> and
        # each <testsuite>).
        for name, (tests, errors, failures, _) in sorted(test_results2(results_dir).items()):
            if tests == 0:
                print('       failed: %s ran no testcase' % name)
                failed += 1
            elif errors or failures:
                print('       with failures: %s' % name)
    if skipped:
        print('(%d skipped or disabled)' % skipped)
    print('%d passed, %d failed' % (passed, failed))
    return 0 if failed == 0 and passed > 0 else 1


if __name__ == '__main__':
    sys.exit(main())
