#!/usr/bin/python3
"""kt_plot_loss_history (scripts/kt_plot_loss_history): a real PNG of the figure's size, with both series' colours
in it, from a loss history as kt_train writes it (epoch 0's train loss nan); a missing, non-regular or malformed CSV
refused with exit 2 and nothing written; an existing output kept without --force, replaced with it; a symbolic link
or the input itself never written; without matplotlib a clear message, exit 1, nothing written."""
import os
import unittest

from figure_script_checks import CsvPngChecks, png_size

HEADER = 'epoch,train_loss,test_loss,seconds,lr\n'
# kt_train's format: "%d,%.9g,%.9g,%.3f,%.6g".
ROWS = ('0,nan,0.912345678,0.000,0\n'
        '1,0.5,0.4,1.234,0.003\n'
        '2,0.1,0.2,1.201,0.002\n'
        '3,0.05,0.1,1.190,0.0003\n')


def pixels_of(path, rgb):
    """How many pixels of the PNG at path have the colour rgb (0-255 each)."""
    import matplotlib.image
    image = matplotlib.image.imread(path)
    return int(((abs(image[:, :, :3] * 255 - rgb) < 1).all(axis=2)).sum())


class KtPlotLossHistory(CsvPngChecks, unittest.TestCase):
    PROG = 'kt_plot_loss_history'
    CSV_NAME, CSV_TEXT, PNG_NAME, SIZE = 'loss_history.csv', HEADER + ROWS, 'loss_history.png', (900, 600)

    def test_draws_the_figure_as_a_png(self):
        result = self.plot('--title', 'loss history: ci_small', self.csv, self.png)
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertEqual(png_size(self.png), (900, 600))
        # Ink of both series: blue train, orange test.
        self.assertGreater(pixels_of(self.png, (31, 119, 180)), 100)
        self.assertGreater(pixels_of(self.png, (255, 127, 14)), 100)
        self.assertEqual([], [f for f in os.listdir(self.tmp) if f.startswith('.')])  # no temporary left

    def test_the_title_is_drawn_as_given(self):
        result = self.plot('--title', 'loss history: $\\frac$ 100 %', self.csv, self.png)  # no mathtext: no error
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertEqual(png_size(self.png), (900, 600))

    def test_a_history_of_epoch_0_alone_is_drawn(self):
        only = self.write('only.csv', HEADER + ROWS.splitlines(True)[0])
        result = self.plot(only, self.png)
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertEqual(png_size(self.png), (900, 600))
        self.assertGreater(pixels_of(self.png, (255, 127, 14)), 5)

    def test_refuses_a_missing_or_malformed_csv_and_writes_nothing(self):
        cases = {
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
        }
        self.assertRefusesEach(cases, HEADER, 20000000, 'a history of 100000 epochs (20000000 bytes at most)')


if __name__ == '__main__':
    import rosunit
    rosunit.unitrun('kt_inverse', 'test_kt_plot_loss_history', KtPlotLossHistory)
