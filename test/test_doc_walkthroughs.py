#!/usr/bin/python3
"""The shell blocks of README.md and of docs/your_own_limb.md run as they stand (tools/run_doc_blocks.py: in order,
in one bash with errexit, a temporary HOME, a master on a free port, a bound per block), print the output lines the
documents mark (and not the error lines they rule out), and leave nothing running. The runner itself is checked on
small documents: a broken command, a missing output line, an unwanted one, a block that does not end, a process left running and a misspelt marker each fail the run."""
import importlib.util
import os
import tempfile
import textwrap
import time
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
_spec = importlib.util.spec_from_file_location('run_doc_blocks', os.path.join(REPO, 'tools', 'run_doc_blocks.py'))
run_doc_blocks = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(run_doc_blocks)


class DocWalkthroughs(unittest.TestCase):
    def run_doc(self, markdown):
        with tempfile.NamedTemporaryFile('w', suffix='.md', delete=False) as f:
            f.write(textwrap.dedent(markdown))
        self.addCleanup(os.remove, f.name)
        lines = []
        run = run_doc_blocks.Run(f.name, REPO, log=lines.append, file_wait=1)
        return run.run(), run, '\n'.join(lines)

    def test_a_good_document_passes(self):
        ok, run, log = self.run_doc('''
            ```sh
            cd "$(mktemp -d)"; X=4
            echo "x is $X"; echo "and more"
            sleep 30 > /dev/null 2>&1 & SLEEPER=$!
            ```
            <!-- doc-test: output -->
            ```
            x is 4
            ...
            ```
            <!-- doc-test: skip: would install something -->
            ```bash
            false
            ```
            <!-- doc-test: output varies -->
            <!-- doc-test: expect: ^and m.re$ -->
            ```
            and more
            ```
            <!-- doc-test: ci: echo "ci $X" -->
            ```sh
            echo slow
            ```
            <!-- doc-test: output -->
            ```
            ci ... 4
            ```
            ```sh
            kill $SLEEPER; wait $SLEEPER || true
            ```
        ''')
        self.assertTrue(ok, log)
        self.assertEqual(len(run.skipped), 2, run.skipped)

    def test_a_broken_command_fails(self):
        ok, run, log = self.run_doc('''
            ```sh
            echo one
            no_such_command_kt
            echo two
            ```
            ```sh
            echo never
            ```
        ''')
        self.assertFalse(ok)
        self.assertIn('exit status 127', log)
        self.assertNotIn('never', log.split('FAILED')[0])

    def test_a_missing_output_line_or_an_unwanted_one_fails(self):
        ok, run, log = self.run_doc('''
            ```sh
            echo "tension: [2.0, 5.0]"; echo "[ERROR] it broke"
            ```
            <!-- doc-test: output -->
            <!-- doc-test: absent: \\[ERROR\\] -->
            ```
            tension: [2.0, 5.0]
            status: 0
            ```
        ''')
        self.assertFalse(ok)
        self.assertIn('expected output line missing: status: 0', log)
        self.assertIn('[ERROR] it broke', log)
        self.assertEqual(len(run.failures), 2, run.failures)

    def test_a_missing_line_in_a_file_and_an_unmatched_regex_fail(self):
        ok, run, log = self.run_doc('''
            ```sh
            cd "$(mktemp -d)"; echo "status: 1" > result.txt
            ```
            <!-- doc-test: output of result.txt -->
            <!-- doc-test: expect: ^status: 0$ -->
            ```
            status: 0
            ```
        ''')
        self.assertFalse(ok)
        self.assertEqual(len(run.failures), 2, run.failures)

    def test_a_block_that_does_not_end_fails(self):
        start = time.monotonic()
        ok, _, log = self.run_doc('''
            <!-- doc-test: timeout: 2 -->
            ```sh
            sleep 60
            ```
        ''')
        self.assertFalse(ok)
        self.assertIn('did not end within 2 s', log)
        self.assertLess(time.monotonic() - start, 50)

    def test_a_process_left_running_fails_and_is_stopped(self):
        ok, _, log = self.run_doc('''
            ```sh
            sleep 300 > /dev/null 2>&1 &
            echo $! > /tmp/kt_doc_test_left.pid
            ```
        ''')
        self.assertFalse(ok)
        self.assertIn('left running', log)
        with open('/tmp/kt_doc_test_left.pid') as f:
            pid = int(f.read())
        os.remove('/tmp/kt_doc_test_left.pid')
        self.assertTrue(run_doc_blocks.ended(pid), 'the runner did not stop process %d' % pid)

    def test_a_misspelt_marker_fails_before_anything_runs(self):
        ok, _, log = self.run_doc('''
            <!-- doc-test: skp: typo -->
            ```sh
            echo ran
            ```
        ''')
        self.assertFalse(ok)
        self.assertIn('does not apply to a shell block', log)
        self.assertNotIn('ran in', log)

    def run_document(self, path):
        lines = []
        start = time.monotonic()
        run = run_doc_blocks.Run(os.path.join(REPO, path), REPO, log=lines.append)
        ok = run.run()
        # What CI did not run is said in the test's output.
        print('%s: %s in %.0f s; %s' % (path, 'passed' if ok else 'FAILED', time.monotonic() - start,
                                        '; '.join(run.skipped) or 'every block ran'))
        self.assertTrue(ok, '\n'.join(lines))

    def test_readme_tour(self):
        self.run_document('README.md')

    def test_your_own_limb_walkthrough(self):
        self.run_document(os.path.join('docs', 'your_own_limb.md'))


if __name__ == '__main__':
    import rosunit
    rosunit.unitrun('kt_soft_limb', 'test_doc_walkthroughs', DocWalkthroughs)
