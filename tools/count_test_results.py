#!/usr/bin/python3
"""Counts the results of every test registered in a CMake/catkin build directory.

Usage: count_test_results.py BUILD_DIR [--ctest-junit FILE] [--only REGEX] [--also BUILD_DIR CTEST_JUNIT]...

The list of tests is what ctest knows (`ctest --show-only=json-v1`), not whatever XML files happen to lie around,
so a test that was registered but left no result counts as a failure, and stale or extra files count for nothing.

- A catkin test (catkin_add_gtest, add_rostest, kt_add_pyunit: its ctest command runs catkin's run_tests.py with
  the path of the JUnit XML the test must write): the testcases of that XML and its tests/failures/errors
  attributes. For a rostest, whose own file only says whether each test node ran, the testcases of each node's
  rosunit-<test-name>.xml. One failure more when the XML shows none but ctest saw the command fail (a crash after
  the XML was written, a node that died); a failure when it ran no testcase at all.
- A plain CMake add_test(): one test, passed or failed as ctest ran it (from ctest's --output-junit file).

--also counts a second build as well (tools/sanitize.sh's build-asan/): the registered tests of that build that its
ctest run selected, i.e. those its --output-junit file lists; without that file (the build or the run failed before
ctest) it counts one failure.

Prints one line per registered test, the failed testcases, and ends with exactly `N passed, N failed`.
Exit status: 0 when nothing failed and at least one testcase passed, 1 otherwise. Standard library only.
"""

import argparse
import json
import os
import re
import subprocess
import sys
import xml.etree.ElementTree as ET


class Counts:
    def __init__(self, passed=0, failed=0, skipped=0):
        self.passed = passed
        self.failed = failed
        self.skipped = skipped
        self.problems = []  # (testcase name, first line of the message)

    def add(self, other):
        self.passed += other.passed
        self.failed += other.failed
        self.skipped += other.skipped
        self.problems += other.problems


def registered_tests(build_dir):
    """[(name, expected JUnit XML path or None)] in ctest's order."""
    out = subprocess.run(['ctest', '--show-only=json-v1'], cwd=build_dir, check=True, stdout=subprocess.PIPE,
                         universal_newlines=True).stdout
    tests = []
    for test in json.loads(out).get('tests', []):
        command = test.get('command') or []
        xml_path = None
        for i, arg in enumerate(command[:-1]):
            if os.path.basename(arg) == 'run_tests.py':
                xml_path = command[i + 1]
                break
        tests.append((test['name'], xml_path))
    return tests


def ctest_outcomes(junit_path):
    """{test name: True (passed) / False (failed or not run)} from ctest --output-junit; {} if there is none."""
    if not junit_path or not os.path.isfile(junit_path):
        return {}
    outcomes = {}
    try:
        root = ET.parse(junit_path).getroot()
    except ET.ParseError:
        return {}
    for case in root.iter('testcase'):
        status = case.get('status', 'run')
        bad = status not in ('run', 'passed') or case.find('failure') is not None or case.find('error') is not None
        outcomes[case.get('name')] = not bad
    return outcomes


def _int(element, name):
    try:
        return int(float(element.get(name, '0')))
    except ValueError:
        return 0


def _first_line(element):
    """The start of a failure's message; gtest's begins with a bare `file:line`, so that one keeps its next line."""
    lines = (element.get('message') or element.text or '').strip().splitlines()
    if len(lines) > 1 and re.match(r'^\S+:\d+$', lines[0]):
        return '%s: %s' % (lines[0], lines[1].strip())
    return lines[0] if lines else ''


# rostest's own result file (rostest-<file>.xml) holds one testcase of this class per <test> of the launch file,
# which only says whether the test node ran; the node's testcases are in rosunit-<test-name>.xml beside it.
ROSTEST_WRAPPER = 'rostest.runner.RosTest'


def _case_name(case):
    if case.get('classname'):
        return '%s.%s' % (case.get('classname'), case.get('name', ''))
    return case.get('name', '?')


def _bad(case):
    bad = case.find('failure')
    return bad if bad is not None else case.find('error')


def _count_cases(cases, totals=None):
    """Counts testcases; `totals`, the file's top element, adds its tests/failures/errors/skipped attributes."""
    counts = Counts()
    case_failed = case_skipped = 0
    for case in cases:
        bad = _bad(case)
        if bad is not None:
            case_failed += 1
            counts.problems.append((_case_name(case), _first_line(bad)))
        elif (case.find('skipped') is not None or case.get('status') == 'notrun' or
              case.get('result') in ('skipped', 'suppressed')):
            case_skipped += 1
    tests, failed, skipped = len(cases), case_failed, case_skipped
    if totals is not None:
        # The top element's attributes (gtest's <testsuites>, or the single <testsuite>) are the file's own totals:
        # trust whichever of them and the testcases says more went wrong.
        tests = max(tests, _int(totals, 'tests'))
        failed = max(failed, _int(totals, 'failures') + _int(totals, 'errors'))
        skipped = max(skipped, _int(totals, 'skipped') + _int(totals, 'disabled'))
        if failed > case_failed:
            counts.problems.append(('(suite)', '%d failure(s)/error(s) reported by the suite attributes'
                                    % (failed - case_failed)))
    counts.failed = failed
    counts.skipped = min(skipped, tests - failed)
    counts.passed = tests - counts.failed - counts.skipped
    return counts


def _count_rostest_wrapper(summary_path, case):
    """One <test> of a rostest: the testcases of its rosunit-<test-name>.xml, or the wrapper itself without one."""
    test_name = case.get('name', '')
    test_name = test_name[len('test'):] if test_name.startswith('test') else test_name
    for c in ' "\'&$!`/\\':  # as rosunit.xml_results_file() names the file
        test_name = test_name.replace(c, '_')
    node_results = os.path.join(os.path.dirname(summary_path), 'rosunit-%s.xml' % test_name)
    if not os.path.isfile(node_results):
        return _count_cases([case])
    counts = count_junit(node_results)
    bad = _bad(case)
    if bad is not None and counts.failed == 0:
        counts.failed = 1
        counts.passed = max(0, counts.passed - 1)
        counts.problems.append((_case_name(case), _first_line(bad)))
    return counts


def count_junit(path):
    """Counts one JUnit XML file (gtest's <testsuites>, rostest's / rosunit's / catkin's <testsuite>)."""
    try:
        root = ET.parse(path).getroot()
    except (ET.ParseError, OSError) as e:
        counts = Counts(failed=1)
        counts.problems.append(('(result file)', 'unreadable %s: %s' % (path, e)))
        return counts

    cases = list(root.iter('testcase'))
    wrappers = [case for case in cases if case.get('classname') == ROSTEST_WRAPPER]
    if not wrappers:
        return _count_cases(cases, root)
    counts = _count_cases([case for case in cases if case.get('classname') != ROSTEST_WRAPPER])
    for case in wrappers:
        counts.add(_count_rostest_wrapper(path, case))
    suite_failed = _int(root, 'failures') + _int(root, 'errors')
    if counts.failed < suite_failed:
        counts.problems.append(('(suite)', '%d failure(s)/error(s) reported by the suite attributes'
                                % (suite_failed - counts.failed)))
        counts.failed = suite_failed
    return counts


def count(tests, outcomes):
    """Counts `tests` ([(ctest name, expected XML path or None)]) given ctest's `outcomes` ({name: passed?}).

    Returns (total Counts, report lines)."""
    total = Counts()
    lines = []
    for name, xml_path in tests:
        ran_ok = outcomes.get(name)  # None: ctest has no record of it
        if xml_path is None:
            label = name
            c = Counts(passed=1) if ran_ok else Counts(failed=1)
            if not ran_ok:
                c.problems.append((name, 'ctest: failed' if ran_ok is False else 'ctest: not run'))
        else:
            label = os.path.join(os.path.basename(os.path.dirname(xml_path)), os.path.basename(xml_path))
            if not os.path.isfile(xml_path):
                c = Counts(failed=1)
                c.problems.append((name, 'no result file %s' % xml_path))
            else:
                c = count_junit(xml_path)
                if c.passed + c.failed + c.skipped == 0:
                    c.failed = 1
                    c.problems.append((name, 'ran no testcase'))
                if c.failed == 0 and ran_ok is False:
                    c.failed = 1
                    c.problems.append((name, 'its command exited non-zero (see the ctest output above)'))
        total.add(c)
        verdict = 'FAIL' if c.failed else 'ok  '
        skipped = ', %d skipped' % c.skipped if c.skipped else ''
        lines.append('%s %-60s %d passed, %d failed%s' % (verdict, label, c.passed, c.failed, skipped))
        for case, message in c.problems:
            lines.append('       failed: %s%s' % (case, ': ' + message if message else ''))
    return total, lines


def count_other_build(build_dir, junit_path):
    """count() of the registered tests of `build_dir` that its ctest JUnit file lists (those ctest selected)."""
    outcomes = ctest_outcomes(junit_path)
    if not outcomes:
        missing = Counts(failed=1)
        missing.problems.append((build_dir, 'no ctest results (%s): its build or run failed before ctest' % junit_path))
        return missing, ['FAIL %-60s 0 passed, 1 failed' % build_dir,
                         '       failed: %s: %s' % missing.problems[0]]
    return count([t for t in registered_tests(build_dir) if t[0] in outcomes], outcomes)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('build_dir')
    parser.add_argument('--ctest-junit', help="the file ctest's --output-junit wrote")
    parser.add_argument('--only', metavar='REGEX', help='count only the tests whose ctest name matches (ctest -R)')
    parser.add_argument('--also', nargs=2, action='append', default=[], metavar=('BUILD_DIR', 'CTEST_JUNIT'),
                        help='also count the tests that ctest ran in another build (those its JUnit file lists)')
    args = parser.parse_args(argv)

    build_dir = os.path.abspath(args.build_dir)
    tests = [t for t in registered_tests(build_dir) if args.only is None or re.search(args.only, t[0])]
    total, lines = count(tests, ctest_outcomes(args.ctest_junit))
    print('==== test results: %d registered test(s) in %s' % (len(tests), args.build_dir))
    for line in lines:
        print(line)
    for other_dir, junit in args.also:
        other_total, other_lines = count_other_build(os.path.abspath(other_dir), junit)
        total.add(other_total)
        print('==== test results in %s' % other_dir)
        for line in other_lines:
            print(line)
    if total.skipped:
        print('(%d testcase(s) skipped or disabled)' % total.skipped)
    if total.passed == 0 and total.failed == 0:
        print('no testcase ran')
    print('%d passed, %d failed' % (total.passed, total.failed))
    return 0 if total.failed == 0 and total.passed > 0 else 1


if __name__ == '__main__':
    sys.exit(main())
