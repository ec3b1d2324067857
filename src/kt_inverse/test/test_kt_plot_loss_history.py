#!/usr/bin/python3
"""kt_plot_loss_history (scripts/kt_plot_loss_history): a real PNG of the figure's size, with both series' colours
in it, from a loss history as kt_train writes it (epoch 0's train loss nan); a missing, non-regular or malformed CSV
refused with exit 2 and nothing written; an existing output kept without --force, replaced with it; a symbolic link
or the input itself never written; without matplotlib a clear message, exit 1, nothing written."""
import os
import shutil
import struct
import subprocess
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.join(HERE, '..', 'scripts', 'kt_plot_loss_history')
HEADER = 'epoch,train_loss,test_loss,seconds,lr\n'
# kt_train's format: "%d,%.9g,%.9g,%.3f,%.6g".
ROWS = ('0,nan,0.912345678,0.000,0\n'
        '1,0.5,0.4,1.234,0.003\n'
        '2,0.1,0.2,1.201,0.002\n'
        '3,0.05,0.1,1.190,0.0003\n')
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


def pixels_of(path, rgb):
    """How many pixels of the PNG at path have the colour rgb (0-255 each)."""
    import matplotlib.image
    image = matplotlib.image.imread(path)
    return int(((abs(image[:, :, :3] * 255 - rgb) < 1).all(axis=2)).sum())


class KtPlotLossHistory(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix='kt_plot_loss_history_test.')
        self.csv = self.write('loss_history.csv', HEADER + ROWS)
        self.png = os.path.join(self.tmp, 'loss_history.png')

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
        self.assertTrue(result.stderr.startswith('kt_plot_loss_history: '), result.stderr)

    def test_draws_the_figure_as_a_png(self):
        result = plot('--title', 'loss history: ci_small', self.csv, self.png)
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertEqual(png_size(self.png), (900, 600))
        # Ink of both series: blue train, orange test.
        self.assertGreater(pixels_of(self.png, (31, 119, 180)), 100)
        self.assertGreater(pixels_of(self.png, (255, 127, 14)), 100)
        self.assertEqual([], [f for f in os.listdir(self.tmp) if f.startswith('.')])  # no temporary left

    def test_the_title_is_drawn_as_given(self):
        result = plot('--title', 'loss history: $\\frac$ 100 %', self.csv, self.png)  # no mathtext: no error
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertEqual(png_size(self.png), (900, 600))

    def test_a_history_of_epoch_0_alone_is_drawn(self):
        only = self.write('only.csv', HEADER + ROWS.splitlines(True)[0])
        result = plot(only, self.png)
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertEqual(png_size(self.png), (900, 600))
        self.assertGreater(pixels_of(self.png, (255, 127, 14)), 5)

    def test_refuses_a_missing_or_malformed_csv_and_writes_nothing(self):
        os.mkfifo(os.path.join(self.tmp, 'fifo.csv'))
        cases = {
            'missing.csv': (None, 'cannot read %s: No such file or directory' % os.path.join(self.tmp, 'missing.csv')),
            'fifo.csv': (None, 'fifo.csv is not a regular file'),
            'empty.csv': ('', 'line 1 must be the header epoch,train_loss,test_loss,seconds,lr, not empty'),
            'header.csv': ('goal_x,goal_y,goal_z\n', 'line 1 must be the header'),
            'noepoch.csv': (HEADER, 'noepoch.csv: no epoch after the header'),
            'short.csv': (HEADER + '0,nan,0.9\n', 'short.csv line 2: 3 fields, expected 5'),
            'word.csv': (HEADER + ROWS + '4,0.1,x,1,0\n', "word.csv line 6: test_loss is not a number: 'x'"),
            'epoch.csv': (HEADER + '0.5,nan,0.9,0,0\n', "epoch.csv line 2: epoch is not a whole number: '0.5'"),
            'order.csv': (HEADER + ROWS + '2,0.1,0.1,1,0\n', 'order.csv line 6: epoch 2 does not follow 3'),
            'nan.csv': (HEADER + '0,nan,nan,0,0\n', 'nan.csv line 2: test_loss is nan, not a finite number >= 0'),
            'inf.csv': (HEADER + '0,inf,0.5,0,0\n', 'inf.csv line 2: train_loss is inf, not a finite number >= 0'),
            'negative.csv': (HEADER + '0,nan,-1,0,0\n', 'negative.csv line 2: test_loss is -1'),
            'lr.csv': (HEADER + '0,nan,0.5,0,fast\n', "lr.csv line 2: lr is not a number: 'fast'"),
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
        existing = self.write('old.png', 'mine')
        self.assertRefused(plot(self.csv, existing), '%s exists (use --force to replace it)' % existing)
        with open(existing) as f:
            self.assertEqual(f.read(), 'mine')
        result = plot('--force', self.csv, existing)
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertEqual(png_size(existing), (900, 600))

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
    rosunit.unitrun('kt_inverse', 'test_kt_plot_loss_history', KtPlotLossHistory)
