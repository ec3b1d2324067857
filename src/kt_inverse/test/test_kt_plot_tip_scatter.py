#!/usr/bin/python3
"""kt_plot_tip_scatter (scripts/kt_plot_tip_scatter): a real PNG of the figure's size from a tip scatter CSV (also
from one without points); a missing, non-regular or malformed CSV refused with exit 2 and nothing written; an
existing output kept without --force, replaced with it; a symbolic link or the input itself never written; without
matplotlib a clear message, exit 1, nothing written."""
import os
import shutil
import struct
import subprocess
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.join(HERE, '..', 'scripts', 'kt_plot_tip_scatter')
HEADER = 'goal_x,goal_y,goal_z,tip_x,tip_y,tip_z,error\n'
ROWS = ('0.5,0.1,-0.1,0.51,0.09,-0.1,0.0141421356\n'
        '0.55,-0.2,0,0.54,-0.2,0.01,0.0141421356\n'
        '0.58,0.01,0.02,0.58,0.011,0.021,0.00141421356\n')
PNG_SIGNATURE = b'\x89PNG\r\n\x1a\n'


def plot(*args, env=None):
    return subprocess.run([SCRIPT] + list(args), capture_output=True, text=True, timeout=120, env=env)


def png_size(path):
    """(width, height) of a PNG's IHDR chunk, after checking the signature."""
    with open(path, 'rb') as f:
        head = f.read(24)
    if head[:8] != PNG_SIGNATURE or head[12:16] != b'IHDR':
        raise AssertionError('%s is not a PNG: %r' % (path, head))
    return struct.unpack('>II', head[16:24])


class KtPlotTipScatter(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix='kt_plot_tip_scatter_test.')
        self.csv = self.write('fig5.csv', HEADER + ROWS)
        self.png = os.path.join(self.tmp, 'fig5.png')

    def tearDown(self):
        shutil.rmtree(self.tmp, ignore_errors=True)

    def write(self, name, text):
        path = os.path.join(self.tmp, name)
        with open(path, 'w') as f:
            f.write(text)
        return path

    def assertRefused(self, result, message, status=2):
        self.assertEqual(result.returncode, status, result.stderr)
        self.assertIn(message, result.stderr)
        self.assertTrue(result.stderr.startswith('kt_plot_tip_scatter: '), result.stderr)

    def test_draws_the_figure_as_a_png(self):
        result = plot('--title', 'desired vs achieved tip, ffnn ($\\frac$)', self.csv, self.png)  # no mathtext
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertEqual(png_size(self.png), (900, 760))
        self.assertGreater(os.path.getsize(self.png), 10000)  # drawn, not an empty canvas
        self.assertEqual([], [f for f in os.listdir(self.tmp) if f.startswith('.')])  # no temporary left

    def test_a_csv_without_points_gives_the_empty_figure(self):
        empty = self.write('empty.csv', HEADER)
        result = plot(empty, self.png)
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertEqual(png_size(self.png), (900, 760))

    def test_refuses_a_missing_or_malformed_csv_and_writes_nothing(self):
        os.mkfifo(os.path.join(self.tmp, 'fifo.csv'))
        cases = {
            'missing.csv': (None, 'cannot read %s: No such file or directory' % os.path.join(self.tmp, 'missing.csv')),
            'fifo.csv': (None, 'fifo.csv is not a regular file'),
            'empty.csv': ('', 'line 1 must be the header goal_x,goal_y,goal_z,tip_x,tip_y,tip_z,error, not empty'),
            'header.csv': ('episode,step,goal_x\n', 'line 1 must be the header'),
            'short.csv': (HEADER + '0.5,0.1,-0.1\n', 'short.csv line 2: 3 fields, expected 7'),
            'word.csv': (HEADER + ROWS + '0.5,0.1,x,0.5,0.1,0.1,0\n', 'word.csv line 5: not a number'),
            'nan.csv': (HEADER + '0.5,0.1,nan,0.5,0.1,0.1,0\n', 'nan.csv line 2: a value is not finite'),
            'far.csv': (HEADER + ROWS + '1e308,0.1,0.1,0.5,0.1,0.1,0\n', 'far.csv line 5: a value beyond 1e+06 m'),
            'long.csv': (HEADER + 'x' * 200000 + '\n', 'long.csv: malformed CSV: field larger than field limit'),
            'binary.csv': (None, 'binary.csv: malformed CSV'),
        }
        with open(os.path.join(self.tmp, 'binary.csv'), 'wb') as f:
            f.write(HEADER.encode() + b'\xff\xfe\x00\x01\n')
        for name, (text, message) in cases.items():
            path = os.path.join(self.tmp, name) if text is None else self.write(name, text)
            with self.subTest(name):
                self.assertRefused(plot(path, self.png), message)
                self.assertFalse(os.path.lexists(self.png))
        self.assertRefused(plot(self.tmp, self.png), 'is not a regular file')

    def test_keeps_an_existing_output_unless_forced(self):
        existing = self.write('fig5.png', 'mine')
        self.assertRefused(plot(self.csv, existing), '%s exists (use --force to replace it)' % existing)
        with open(existing) as f:
            self.assertEqual(f.read(), 'mine')
        result = plot('--force', self.csv, existing)
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertEqual(png_size(existing), (900, 760))

    def test_never_writes_through_a_link_nor_onto_its_input(self):
        target = self.write('other.png', 'other')
        link = os.path.join(self.tmp, 'link.png')
        os.symlink(target, link)
        self.assertRefused(plot('--force', self.csv, link), 'is a symbolic link')
        with open(target) as f:
            self.assertEqual(f.read(), 'other')
        self.assertRefused(plot('--force', self.csv, self.csv), 'is the input')
        with open(self.csv) as f:
            self.assertEqual(f.read(), HEADER + ROWS)

    def test_a_folder_that_does_not_exist_is_a_failed_write(self):
        missing = os.path.join(self.tmp, 'missing', 'fig5.png')
        result = plot(self.csv, missing)
        self.assertRefused(result, 'cannot write %s: No such file or directory' % missing, status=1)

    def test_bad_arguments(self):
        self.assertEqual(plot().returncode, 2)
        self.assertEqual(plot(self.csv, self.png, '--colour', 'red').returncode, 2)
        self.assertFalse(os.path.lexists(self.png))

    def test_without_matplotlib_says_so_and_writes_nothing(self):
        fake = os.path.join(self.tmp, 'fake')
        os.makedirs(os.path.join(fake, 'matplotlib'))
        with open(os.path.join(fake, 'matplotlib', '__init__.py'), 'w') as f:
            f.write('raise ImportError("No module named \'matplotlib\'")\n')
        env = dict(os.environ)
        env['PYTHONPATH'] = fake + os.pathsep + env.get('PYTHONPATH', '')
        result = plot(self.csv, self.png, env=env)
        self.assertRefused(result, "cannot import matplotlib (Debian's python3-matplotlib)", status=1)
        self.assertFalse(os.path.lexists(self.png))


if __name__ == '__main__':
    import rosunit
    rosunit.unitrun('kt_inverse', 'test_kt_plot_tip_scatter', KtPlotTipScatter)
