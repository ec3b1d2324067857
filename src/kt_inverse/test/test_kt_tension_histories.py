#!/usr/bin/python3
"""kt_tension_histories (scripts/kt_tension_histories): the same lines for the same seed; a walk moves every tension
by small steps within [0, --max-tension]; jumps are uniform sets; pulled sets each follow a release to 0 N; bad
arguments are refused with exit status 2 and nothing on stdout."""
import os
import subprocess
import sys
import unittest

SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'scripts', 'kt_tension_histories')


def run(*arguments):
    done = subprocess.run([sys.executable, SCRIPT, *arguments], capture_output=True, text=True, check=False)
    rows = [[float(v) for v in line.split()] for line in done.stdout.splitlines()]
    return done.returncode, rows, done.stderr


class TensionHistories(unittest.TestCase):

    def test_the_same_seed_gives_the_same_lines_and_another_seed_others(self):
        self.assertEqual(run('--kind', 'jumps', '--count', '20', '--seed', '3'),
                         run('--kind', 'jumps', '--count', '20', '--seed', '3'))
        self.assertNotEqual(run('--kind', 'jumps', '--count', '20', '--seed', '3')[1],
                            run('--kind', 'jumps', '--count', '20', '--seed', '4')[1])

    def test_a_walk_moves_by_small_steps_from_rest_within_the_box(self):
        status, rows, _ = run('--kind', 'walk', '--count', '500', '--seed', '1', '--step', '0.4',
                              '--max-tension', '3')
        self.assertEqual(0, status)
        self.assertEqual(500, len(rows))
        previous = [0.0] * 4
        for row in rows:
            self.assertEqual(4, len(row))
            for t, p in zip(row, previous):
                self.assertTrue(0.0 <= t <= 3.0, row)
                self.assertLess(abs(t - p), 0.4 * 6, (row, previous))
            previous = row
        self.assertTrue(any(t == 3.0 for row in rows for t in row), 'the walk reaches the upper bound')
        self.assertTrue(any(t == 0.0 for row in rows[10:] for t in row), 'and the lower one')

    def test_jumps_are_uniform_and_pulled_sets_follow_a_release(self):
        status, jumps, _ = run('--kind', 'jumps', '--count', '400', '--seed', '2')
        self.assertEqual(0, status)
        values = [t for row in jumps for t in row]
        self.assertTrue(all(0.0 <= t <= 10.0 for t in values))
        self.assertAlmostEqual(5.0, sum(values) / len(values), delta=0.3)
        status, pulled, _ = run('--kind', 'pulled', '--count', '50', '--seed', '2')
        self.assertEqual(0, status)
        self.assertEqual(100, len(pulled))
        for k in range(0, 100, 2):
            self.assertEqual([0.0] * 4, pulled[k])
            self.assertNotEqual([0.0] * 4, pulled[k + 1])

    def test_bad_arguments_are_refused(self):
        for arguments in (['--count', '3'], ['--kind', 'spiral', '--count', '3'], ['--kind', 'walk'],
                          ['--kind', 'walk', '--count', '0'], ['--kind', 'walk', '--count', 'x'],
                          ['--kind', 'walk', '--count', '3', '--step', 'nan'],
                          ['--kind', 'walk', '--count', '3', '--max-tension', '-1'],
                          ['--kind', 'walk', '--count', '3', '--seed', '-2']):
            status, rows, err = run(*arguments)
            self.assertEqual(2, status, arguments)
            self.assertEqual([], rows, arguments)
            self.assertIn('kt_tension_histories: error:', err, arguments)


if __name__ == '__main__':
    import rosunit
    rosunit.unitrun('kt_inverse', 'test_kt_tension_histories', TensionHistories)
