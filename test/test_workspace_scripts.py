#!/usr/bin/python3
"""Checks that the workspace scripts stay honest.

- The README lists exactly the Debian packages that tools/setup.sh installs (tools/debian-packages.txt).
- .ci/run runs README command (2), tools/test.sh.
- tools/count_test_results.py counts right: run for real on a small ctest project whose tests pass, fail, crash,
  leave no result or run nothing, through catkin's own run_tests.py, as tools/test.sh runs them.
"""

import os
import re
import shutil
import subprocess
import sys
import tempfile
import unittest
import xml.etree.ElementTree as ET

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(REPO, 'tools'))

import count_test_results  # noqa: E402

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
    """Builds a ctest project by hand (a CTestTestfile.cmake), runs it with ctest as tools/test.sh does, counts."""

    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix='kt_count_')
        self.results = os.path.join(self.dir, 'test_results', 'pkg')
        os.makedirs(self.results)
        self.tests = []

    def tearDown(self):
        shutil.rmtree(self.dir)

    def fixture(self, name, text):
        path = os.path.join(self.dir, name)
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

    def run_counter(self):
        self.fixture('CTestTestfile.cmake', '\n'.join(self.tests) + '\n')
        junit = os.path.join(self.dir, 'ctest-junit.xml')
        subprocess.run(['ctest', '--output-junit', junit], cwd=self.dir, stdout=subprocess.DEVNULL,
                       stderr=subprocess.DEVNULL)
        done = subprocess.run(['/usr/bin/python3', os.path.join(REPO, 'tools', 'count_test_results.py'), self.dir,
                               '--ctest-junit', junit], stdout=subprocess.PIPE, universal_newlines=True)
        lines = done.stdout.strip().splitlines()
        return done.returncode, lines[-1], done.stdout

    def test_all_passing(self):
        ok = self.fixture('ok.xml', GTEST_PASSED)
        self.add_catkin_test('ok', 'cp %s {xml}' % ok)
        self.add_plain_test('plain_ok', '/bin/true')
        rc, last, out = self.run_counter()
        self.assertEqual('3 passed, 0 failed', last, out)  # 2 gtest cases (one disabled) + 1 plain test
        self.assertEqual(0, rc, out)

    def test_failures_of_every_kind(self):
        ok = self.fixture('ok.xml', GTEST_PASSED)
        failed = self.fixture('failed.xml', GTEST_FAILED)
        error = self.fixture('error.xml', ROSTEST_ERROR)
        empty = self.fixture('empty.xml', EMPTY_SUITE)
        garbage = self.fixture('garbage.xml', '<testsuites tests="1"')
        self.add_catkin_test('ok', 'cp %s {xml}' % ok)  # 2 passed
        self.add_catkin_test('failed', 'cp %s {xml}; false' % failed)  # 1 passed, 1 failed
        self.add_catkin_test('error', 'cp %s {xml}' % error)  # 1 passed, 1 failed
        self.add_catkin_test('crash_after_xml', 'cp %s {xml}; kill -SEGV $$' % ok)  # 2 passed, 1 failed
        self.add_catkin_test('no_xml', 'true')  # 1 failed (catkin writes MISSING-<name>.xml instead)
        self.add_catkin_test('nothing_ran', 'cp %s {xml}' % empty)  # 1 failed
        self.add_catkin_test('garbage', 'cp %s {xml}' % garbage)  # 1 failed
        self.add_plain_test('plain_fail', '/bin/false')  # 1 failed
        rc, last, out = self.run_counter()
        self.assertEqual('6 passed, 7 failed', last, out)
        self.assertNotEqual(0, rc)
        self.assertIn('Arc.Tip', out)
        self.assertIn('node died', out)

    def test_rostest_counts_the_testcases_of_its_test_nodes(self):
        summary = self.fixture('summary.xml', ROSTEST_SUMMARY)
        state = self.fixture('state.xml', ROSUNIT_STATE)
        rate = self.fixture('rate.xml', GTEST_PASSED)  # a C++ test node (add_rostest_gtest) writes gtest XML
        self.add_catkin_test('limb', 'cp %s {xml}; cp %s %s; cp %s %s; false' % (
            summary, state, os.path.join(self.results, 'rosunit-limb_state.xml'),
            rate, os.path.join(self.results, 'rosunit-limb_rate.xml')))
        rc, last, out = self.run_counter()
        # limb_state: 1 passed, 1 failed; limb_rate: 2 passed (1 disabled); limb_crashed: no results, 1 failed.
        self.assertEqual('3 passed, 2 failed', last, out)
        self.assertNotEqual(0, rc)
        self.assertIn('tip x', out)
        self.assertIn('did not generate test results', out)

    def test_a_registered_test_without_result_is_a_failure(self):
        # The XML is missing altogether (here: ctest never ran the test, as when ctest itself is interrupted).
        tests = [('_ctest_pkg_gtest_gone', os.path.join(self.results, 'gtest-gone.xml'))]
        total, lines = count_test_results.count(tests, {})
        self.assertEqual((0, 1), (total.passed, total.failed))
        self.assertIn('no result file', '\n'.join(lines))

    def test_stale_results_do_not_count(self):
        # An XML lying in test_results that no registered test names is ignored.
        self.fixture(os.path.join('test_results', 'pkg', 'gtest-stale.xml'), GTEST_FAILED)
        self.add_plain_test('plain_ok', '/bin/true')
        rc, last, out = self.run_counter()
        self.assertEqual('1 passed, 0 failed', last, out)
        self.assertEqual(0, rc)

    def test_also_counts_what_ctest_ran_in_a_second_build(self):
        # tools/sanitize.sh's build-asan/: registered are more tests than its ctest -R runs; only those count.
        other = os.path.join(self.dir, 'other')
        os.makedirs(os.path.join(other, 'test_results', 'pkg'))
        failed = self.fixture('failed.xml', GTEST_FAILED)
        xml = os.path.join(other, 'test_results', 'pkg', 'gtest-selected.xml')
        with open(os.path.join(other, 'CTestTestfile.cmake'), 'w') as f:
            f.write('add_test(_ctest_pkg_gtest_selected "/usr/bin/python3" "%s" "%s" "--return-code" "cp %s %s")\n'
                    'add_test(fuzz_ok /bin/true)\nadd_test(not_selected /bin/false)\n'
                    % (RUN_TESTS_PY, xml, failed, xml))
        other_junit = os.path.join(other, 'ctest-junit.xml')
        subprocess.run(['ctest', '-R', '^(_ctest|fuzz)', '--output-junit', other_junit], cwd=other,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        self.add_plain_test('plain_ok', '/bin/true')
        self.fixture('CTestTestfile.cmake', '\n'.join(self.tests) + '\n')
        junit = os.path.join(self.dir, 'ctest-junit.xml')
        subprocess.run(['ctest', '--output-junit', junit], cwd=self.dir, stdout=subprocess.DEVNULL,
                       stderr=subprocess.DEVNULL)
        counter = ['/usr/bin/python3', os.path.join(REPO, 'tools', 'count_test_results.py'), self.dir,
                   '--ctest-junit', junit, '--also', other]
        done = subprocess.run(counter + [other_junit], stdout=subprocess.PIPE, universal_newlines=True)
        # plain_ok 1 passed; selected: 1 passed, 1 failed; fuzz_ok 1 passed; not_selected not counted.
        self.assertEqual('3 passed, 1 failed', done.stdout.strip().splitlines()[-1], done.stdout)
        self.assertNotIn('not_selected', done.stdout)
        self.assertNotEqual(0, done.returncode)
        # Without its JUnit file (the build failed before ctest), the second build is one failure.
        done = subprocess.run(counter + [os.path.join(other, 'missing.xml')], stdout=subprocess.PIPE,
                              universal_newlines=True)
        self.assertEqual('1 passed, 1 failed', done.stdout.strip().splitlines()[-1], done.stdout)
        self.assertIn('no ctest results', done.stdout)

    def test_no_test_at_all_fails(self):
        rc, last, out = self.run_counter()
        self.assertEqual('0 passed, 0 failed', last, out)
        self.assertNotEqual(0, rc)


if __name__ == '__main__':
    import rosunit
    # Every TestCase of this file; the result XML goes where --gtest_output=xml:<file> says (kt_add_pyunit).
    rosunit.unitrun('kt_soft_limb', 'test_workspace_scripts', '__main__')
