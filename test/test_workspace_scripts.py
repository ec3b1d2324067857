#!/usr/bin/python3
"""Checks that the workspace scripts stay honest.

- The README lists exactly the Debian packages that tools/setup.sh installs (tools/debian-packages.txt).
- .ci/run runs README command (2), tools/test.sh.
- tools/count_test_results.py counts right: run for real on a small ctest project whose tests pass, fail, crash,
  leave no result or run nothing, through catkin's own run_tests.py, as tools/test.sh runs them, and on another
  JUnit file (the isolated build's).
"""

import os
import re
import shutil
import subprocess
import tempfile
import unittest
import xml.etree.ElementTree as ET

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RUN_TESTS_PY = '/usr/share/catkin/cmake/test/run_tests.py'

GTEST_PASSED = """<?xml version="1.0" encoding="UTF-8"?>
<testsuites tests="3" failures="0" disabled="1" errors="0" time="0.1" name="AllTests">
  <testsuite name="Arc" tests="3" failures="0" disabled="1" errors="0" time="0.1">
    <testcase name="Straight" status="run" result="completed" time="0" classname="Arc" />
    <testcase name="Bent" status="run" result="completed" time="0" classname="Arc" />
    <testcase name="DISABLED_Slow" status="notrun" result="suppressed" time="0" classname="Arc" />
  </testsuite>
</testsuites>
"""

GTEST_FAILED = """<?xml version="1.0" encoding="UTF-8"?>
<testsuites tests="2" failures="1" disabled="0" errors="0" time="0.1" name="AllTests">
  <testsuite name="Arc" tests="2" failures="1" disabled="0" errors="0" time="0.1">
    <testcase name="Straight" status="run" result="completed" time="0" classname="Arc" />
    <testcase name="Tip" status="run" result="completed" time="0" classname="Arc">
      <failure message="Expected equality of these values:&#x0A;  0.6&#x0A;  0.5" type=""><![CDATA[...]]></failure>
    </testcase>
  </testsuite>
</testsuites>
"""

ROSTEST_ERROR = """<?xml version="1.0" encoding="utf-8"?>
<testsuite errors="1" failures="0" name="unittest.suite.TestSuite" tests="2" time="1.0">
  <testcase classname="limb_sim.LimbSim" name="test_state" time="0.5"></testcase>
  <testcase classname="limb_sim.LimbSim" name="test_rate" time="0.5">
    <error type="Exception">node died</error>
  </testcase>
</testsuite>
"""

# rostest's own file: one testcase per <test> of the launch file, passed when the test node wrote results.
ROSTEST_SUMMARY = """<?xml version="1.0" encoding="utf-8"?>
<testsuite errors="0" failures="1" name="unittest.suite.TestSuite" tests="3" time="3.0">
  <testcase classname="rostest.runner.RosTest" name="testlimb_state" time="1.0" />
  <testcase classname="rostest.runner.RosTest" name="testlimb_rate" time="1.0" />
  <testcase classname="rostest.runner.RosTest" name="testlimb_crashed" time="1.0">
    <failure type="AssertionError">False is not true : test [limb_crashed] did not generate test results</failure>
  </testcase>
</testsuite>
"""

# The node of test limb_state (rosunit-limb_state.xml): 2 testcases, 1 failed.
ROSUNIT_STATE = """<?xml version="1.0" encoding="utf-8"?>
<testsuite errors="0" failures="1" name="unittest.suite.TestSuite" tests="2" time="0.1">
  <testcase classname="__main__.LimbState" name="test_tip" time="0.0">
    <failure type="AssertionError">0.5 != 0.6 : tip x</failure>
  </testcase>
  <testcase classname="__main__.LimbState" name="test_converged" time="0.0" />
</testsuite>
"""

# A JUnit file of another run (tools/isolated_build.sh's): its testcases count one by one.
ISOLATED_STEPS = """<?xml version="1.0" encoding="UTF-8"?>
<testsuite name="isolated_install" tests="3" failures="1" errors="0">
  <testcase classname="isolated_install" name="libraries" />
  <testcase classname="isolated_install" name="kt_ik"><failure message="kt_ik did not run" /></testcase>
  <testcase classname="isolated_install" name="kt_forward" />
</testsuite>
"""

EMPTY_SUITE = """<?xml version="1.0" encoding="UTF-8"?>
<testsuites tests="0" failures="0" disabled="0" errors="0" time="0" name="AllTests">
</testsuites>
"""


def packages_of(lines):
    """The package names of a list in tools/debian-packages.txt's format."""
    names = []
    for line in lines:
        line = line.split('#', 1)[0].strip()
        if line:
            names.append(line)
    return names


class PackageList(unittest.TestCase):
    def test_setup_sh_installs_the_listed_packages(self):
        with open(os.path.join(REPO, 'tools', 'debian-packages.txt')) as f:
            listed = packages_of(f)
        from_setup = subprocess.run(['bash', os.path.join(REPO, 'tools', 'setup.sh'), '--list'], check=True,
                                    stdout=subprocess.PIPE, universal_newlines=True).stdout.split()
        self.assertEqual(listed, from_setup)
        self.assertEqual(len(set(listed)), len(listed), 'a package is listed twice')
        for must in ('catkin', 'ros-core', 'libgtest-dev', 'librostest-dev', 'cmake', 'g++'):
            self.assertIn(must, listed)

    def test_readme_lists_the_same_packages(self):
        with open(os.path.join(REPO, 'tools', 'debian-packages.txt')) as f:
            listed = packages_of(f)
        with open(os.path.join(REPO, 'README.md')) as f:
            readme = f.read()
        block = re.search(r'<!-- debian-packages:begin -->\s*```\n(.*?)```\s*<!-- debian-packages:end -->', readme,
                          re.S)
        self.assertIsNotNone(block, 'README.md has no debian-packages:begin/end block')
        self.assertEqual(listed, packages_of(block.group(1).splitlines()),
                         'README.md and tools/debian-packages.txt list different packages')


class CiEntryPoint(unittest.TestCase):
    def test_ci_runs_command_two(self):
        path = os.path.join(REPO, '.ci', 'run')
        self.assertTrue(os.access(path, os.X_OK), '.ci/run is not executable')
        with open(path) as f:
            text = f.read()
        self.assertTrue(text.startswith('#!/usr/bin/env bash\n'))
        self.assertRegex(text, r'(?m)^exec bash tools/test\.sh\b')
        with open(os.path.join(REPO, 'README.md')) as f:
            self.assertIn('bash tools/test.sh', f.read())


class IsolatedBuild(unittest.TestCase):
    """tools/isolated_build.sh's arguments and JUnit file, without a build (a folder that is no install space)."""

    SCRIPT = os.path.join(REPO, 'tools', 'isolated_build.sh')
    STEPS = ['libraries', 'bringup_goal', 'kt_ik', 'kt_forward']

    def setUp(self):
        # Characters that XML must escape, in the path the failure messages quote.
        self.dir = tempfile.mkdtemp(prefix='isolated_build_test.&<"\'>')
        self.addCleanup(shutil.rmtree, self.dir)

    def run_script(self, *args):
        return subprocess.run(['bash', self.SCRIPT] + list(args), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                              universal_newlines=True, timeout=120)

    def test_bad_arguments_are_refused_before_anything_is_done(self):
        junit = os.path.join(self.dir, 'results.xml')
        # Each with a --prefix where it can have one: a script that took the arguments would not start a build.
        for args in (['--prefix', self.dir, '--bogus'], ['--prefix', self.dir, '--junit'], ['--prefix'],
                     ['--prefix', ''], ['--prefix', self.dir, '--install'], ['--run', '--prefix', self.dir],
                     ['--prefix', self.dir, '--junit', self.dir], ['--prefix', self.dir, '--junit', junit, 'extra']):
            done = self.run_script(*args)
            self.assertEqual(2, done.returncode, (args, done.stderr))
            self.assertIn('isolated_build.sh: ', done.stderr, args)
            self.assertEqual([], os.listdir(self.dir), args)

    def test_junit_file_has_one_failed_testcase_per_step_that_could_not_run(self):
        junit = os.path.join(self.dir, 'kt_soft_limb', 'isolated_install.xml')
        done = self.run_script('--prefix', self.dir, '--junit', junit)
        self.assertEqual(1, done.returncode, done.stderr)
        self.assertIn('0 steps passed, 4 failed', done.stdout)
        suite = ET.parse(junit).getroot()
        self.assertEqual('testsuite', suite.tag)
        self.assertEqual(('4', '4'), (suite.get('tests'), suite.get('failures')))
        self.assertEqual(self.STEPS, [case.get('name') for case in suite.iter('testcase')])
        for case in suite.iter('testcase'):
            failure = case.find('failure')
            self.assertIsNotNone(failure, case.get('name'))
            self.assertIn('no %s/setup.bash: not an install space' % self.dir, failure.get('message'))

    def test_test_command_runs_it_unless_switched_off(self):
        with open(os.path.join(REPO, 'tools', 'test.sh')) as f:
            text = f.read()
        self.assertRegex(text, r'"\$\{KT_ISOLATED:-1\}" != 0')
        self.assertRegex(text, r'tools/isolated_build\.sh" --run --junit "\$results/kt_soft_limb/isolated_install\.xml"')


class Counting(unittest.TestCase):
    """Builds a ctest project by hand (a CTestTestfile.cmake), runs it with ctest as tools/test.sh does, counts.

    One count per ctest test (ctest's JUnit file), each testcase of another JUnit file, one failure per result file
    that ran no testcase."""

    COUNTER = ['/usr/bin/python3', os.path.join(REPO, 'tools', 'count_test_results.py')]

    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix='kt_count_')
        self.results = os.path.join(self.dir, 'test_results', 'pkg')
        os.makedirs(self.results)
        self.tests = []

    def tearDown(self):
        shutil.rmtree(self.dir)

    def fixture(self, name, text):
        path = os.path.join(self.dir, name)
        os.makedirs(os.path.dirname(path), exist_ok=True)
        with open(path, 'w') as f:
            f.write(text)
        return path

    def add_catkin_test(self, name, command):
        """A test registered like catkin_run_tests_target() does: run_tests.py <xml> --return-code <command>."""
        xml = os.path.join(self.results, 'gtest-%s.xml' % name)
        self.tests.append('add_test(_ctest_pkg_gtest_%s "/usr/bin/python3" "%s" "%s" "--return-code" "%s")'
                          % (name, RUN_TESTS_PY, xml, command.replace('{xml}', xml)))

    def add_plain_test(self, name, command):
        self.tests.append('add_test(%s %s)' % (name, command))

    def run_ctest(self, directory, tests, *ctest_args):
        with open(os.path.join(directory, 'CTestTestfile.cmake'), 'w') as f:
            f.write('\n'.join(tests) + '\n')
        junit = os.path.join(directory, 'ctest-junit.xml')
        subprocess.run(['ctest', '--output-junit', junit] + list(ctest_args), cwd=directory,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        return junit

    def count(self, *args):
        done = subprocess.run(self.COUNTER + list(args), stdout=subprocess.PIPE, universal_newlines=True)
        return done.returncode, done.stdout.strip().splitlines()[-1], done.stdout

    def run_counter(self, *extra_junit):
        junit = self.run_ctest(self.dir, self.tests)
        return self.count('--results', os.path.join(self.dir, 'test_results'), junit, *extra_junit)

    def test_all_passing(self):
        ok = self.fixture('ok.xml', GTEST_PASSED)
        self.add_catkin_test('ok', 'cp %s {xml}' % ok)
        self.add_plain_test('plain_ok', '/bin/true')
        rc, last, out = self.run_counter()
        self.assertEqual('2 passed, 0 failed', last, out)
        self.assertEqual(0, rc, out)

    def test_failures_of_every_kind(self):
        ok = self.fixture('ok.xml', GTEST_PASSED)
        failed = self.fixture('failed.xml', GTEST_FAILED)
        error = self.fixture('error.xml', ROSTEST_ERROR)
        empty = self.fixture('empty.xml', EMPTY_SUITE)
        garbage = self.fixture('garbage.xml', '<testsuites tests="1"')
        self.add_catkin_test('ok', 'cp %s {xml}' % ok)  # passed
        self.add_catkin_test('failed', 'cp %s {xml}; false' % failed)  # failed
        self.add_catkin_test('failed_rc0', 'cp %s {xml}' % failed)  # failed: run_tests.py reads the XML
        self.add_catkin_test('error', 'cp %s {xml}' % error)  # failed
        self.add_catkin_test('crash_after_xml', 'cp %s {xml}; kill -SEGV $$' % ok)  # failed
        self.add_catkin_test('no_xml', 'true')  # failed (catkin writes MISSING-<name>.xml instead)
        self.add_catkin_test('nothing_ran', 'cp %s {xml}' % empty)  # its ctest test passed; its file: 1 failed
        self.add_catkin_test('garbage', 'cp %s {xml}' % garbage)  # failed
        self.add_plain_test('plain_fail', '/bin/false')  # failed
        self.add_plain_test('not_built', '/nonexistent/test_binary')  # failed (ctest: not run)
        rc, last, out = self.run_counter()
        self.assertEqual('2 passed, 9 failed', last, out)
        self.assertNotEqual(0, rc)
        for name in ('_ctest_pkg_gtest_failed', '_ctest_pkg_gtest_crash_after_xml', '_ctest_pkg_gtest_no_xml',
                     '_ctest_pkg_gtest_garbage', 'plain_fail', 'not_built'):
            self.assertRegex(out, r'failed: %s\n' % name)
        self.assertIn('with failures: pkg/gtest-failed.xml', out)
        self.assertIn('with failures: pkg/MISSING-gtest-no_xml.xml', out)
        self.assertIn('failed: pkg/gtest-nothing_ran.xml ran no testcase', out)

    def test_rostest_failures_are_listed_by_their_result_files(self):
        summary = self.fixture('summary.xml', ROSTEST_SUMMARY)
        state = self.fixture('state.xml', ROSUNIT_STATE)
        rate = self.fixture('rate.xml', GTEST_PASSED)  # a C++ test node (add_rostest_gtest) writes gtest XML
        self.add_catkin_test('limb', 'cp %s {xml}; cp %s %s; cp %s %s; false' % (
            summary, state, os.path.join(self.results, 'rosunit-limb_state.xml'),
            rate, os.path.join(self.results, 'rosunit-limb_rate.xml')))
        rc, last, out = self.run_counter()
        self.assertEqual('0 passed, 1 failed', last, out)
        self.assertNotEqual(0, rc)
        self.assertIn('with failures: pkg/rosunit-limb_state.xml', out)
        self.assertIn('with failures: pkg/gtest-limb.xml', out)
        self.assertNotIn('rosunit-limb_rate.xml', out)

    def test_another_junit_file_counts_each_testcase(self):
        # tools/isolated_build.sh's file, as tools/test.sh passes it.
        self.add_plain_test('plain_ok', '/bin/true')
        isolated = self.fixture(os.path.join('test_results', 'kt_soft_limb', 'isolated_install.xml'), ISOLATED_STEPS)
        rc, last, out = self.run_counter(isolated)
        self.assertEqual('3 passed, 1 failed', last, out)
        self.assertRegex(out, r'failed: kt_ik\n')
        self.assertNotEqual(0, rc)
        with open(os.path.join(REPO, 'tools', 'test.sh')) as f:
            self.assertIn('junit_files+=("$results/kt_soft_limb/isolated_install.xml")', f.read())

    def test_a_run_without_its_junit_file_is_a_failure(self):
        # ctest interrupted, or a build that failed before ctest: no file to count.
        rc, last, out = self.count(os.path.join(self.dir, 'missing.xml'))
        self.assertEqual('0 passed, 1 failed', last, out)
        self.assertIn('missing.xml: no results', out)
        self.assertNotEqual(0, rc)

    def test_results_that_no_test_wrote_do_not_count(self):
        # An XML lying in test_results with failures counts for nothing: tools/test.sh clears the folder first.
        self.fixture(os.path.join('test_results', 'pkg', 'gtest-stale.xml'), GTEST_FAILED)
        self.add_plain_test('plain_ok', '/bin/true')
        rc, last, out = self.run_counter()
        self.assertEqual('1 passed, 0 failed', last, out)
        self.assertEqual(0, rc)

    def test_counts_what_ctest_ran_in_a_second_build(self):
        # tools/sanitize.sh's build-asan/: registered are more tests than its ctest -R runs; only those count.
        other = os.path.join(self.dir, 'other')
        os.makedirs(os.path.join(other, 'test_results', 'pkg'))
        failed = self.fixture('failed.xml', GTEST_FAILED)
        xml = os.path.join(other, 'test_results', 'pkg', 'gtest-selected.xml')
        other_junit = self.run_ctest(other, [
            'add_test(_ctest_pkg_gtest_selected "/usr/bin/python3" "%s" "%s" "--return-code" "cp %s %s")'
            % (RUN_TESTS_PY, xml, failed, xml), 'add_test(fuzz_ok /bin/true)', 'add_test(not_selected /bin/false)'],
            '-R', '^(_ctest|fuzz)')
        self.add_plain_test('plain_ok', '/bin/true')
        junit = self.run_ctest(self.dir, self.tests)
        rc, last, out = self.count('--results', os.path.join(other, 'test_results'), junit, other_junit)
        # plain_ok and fuzz_ok passed; selected failed; not_selected not counted.
        self.assertEqual('2 passed, 1 failed', last, out)
        self.assertNotIn('not_selected', out)
        self.assertIn('with failures: pkg/gtest-selected.xml', out)
        self.assertNotEqual(0, rc)
        # Without its JUnit file (the build failed before ctest), the second build is one failure.
        rc, last, out = self.count(junit, os.path.join(other, 'missing.xml'))
        self.assertEqual('1 passed, 1 failed', last, out)
        self.assertNotEqual(0, rc)
        with open(os.path.join(REPO, 'tools', 'test.sh')) as f:
            self.assertIn('junit_files+=("$repo/build-asan/ctest-junit.xml")', f.read())

    def test_no_test_at_all_fails(self):
        rc, last, out = self.run_counter()
        self.assertEqual('0 passed, 0 failed', last, out)
        self.assertNotEqual(0, rc)


if __name__ == '__main__':
    import rosunit
    # Every TestCase of this file; the result XML goes where --gtest_output=xml:<file> says (kt_add_pyunit).
    rosunit.unitrun('kt_soft_limb', 'test_workspace_scripts', '__main__')
