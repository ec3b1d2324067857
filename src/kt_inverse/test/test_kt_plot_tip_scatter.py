#!/usr/bin/python3
"""kt_plot_tip_scatter (scripts/kt_plot_tip_scatter): a real PNG of the figure's size from a tip scatter CSV (also
from one without points); a missing, non-regular or malformed CSV refused with exit 2 and nothing written; an
existing output kept without --force, replaced with it; a symbolic link or the input itself never written; without
matplotlib a clear message, exit 1, nothing written."""
import os
import unittest

from figure_script_checks import CsvPngChecks, png_size

HEADER = 'goal_x,goal_y,goal_z,tip_x,tip_y,tip_z,error\n'
ROWS = ('0.5,0.1,-0.1,0.51,0.09,-0.1,0.0141421356\n'
        '0.55,-0.2,0,0.54,-0.2,0.01,0.0141421356\n'
        '0.58,0.01,0.02,0.58,0.011,0.021,0.00141421356\n')


class KtPlotTipScatter(CsvPngChecks, unittest.TestCase):
    PROG = 'kt_plot_tip_scatter'
    CSV_NAME, CSV_TEXT, PNG_NAME, SIZE = 'fig5.csv', HEADER + ROWS, 'fig5.png', (900, 760)

    def test_draws_the_figure_as_a_png(self):
        result = self.plot('--title', 'desired vs achieved tip, ffnn ($\\frac$)', self.csv, self.png)  # no mathtext
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertEqual(png_size(self.png), (900, 760))
        self.assertGreater(os.path.getsize(self.png), 10000)  # drawn, not an empty canvas
        self.assertEqual([], [f for f in os.listdir(self.tmp) if f.startswith('.')])  # no temporary left

    def test_a_csv_without_points_gives_the_empty_figure(self):
        empty = self.write('empty.csv', HEADER)
        result = self.plot(empty, self.png)
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertEqual(png_size(self.png), (900, 760))

    def test_refuses_a_missing_or_malformed_csv_and_writes_nothing(self):
        cases = {
            'empty.csv': ('', 'line 1 must be the header goal_x,goal_y,goal_z,tip_x,tip_y,tip_z,error, not empty'),
            'header.csv': ('episode,step,goal_x\n', 'line 1 must be the header'),
            'short.csv': (HEADER + '0.5,0.1,-0.1\n', 'short.csv line 2: 3 fields, expected 7'),
            'word.csv': (HEADER + ROWS + '0.5,0.1,x,0.5,0.1,0.1,0\n', 'word.csv line 5: not a number'),
            'nan.csv': (HEADER + '0.5,0.1,nan,0.5,0.1,0.1,0\n', 'nan.csv line 2: a value is not finite'),
            'far.csv': (HEADER + ROWS + '1e308,0.1,0.1,0.5,0.1,0.1,0\n', 'far.csv line 5: a value beyond 1e+06 m'),
            'long.csv': (HEADER + 'x' * 200000 + '\n', 'long.csv: malformed CSV: field larger than field limit'),
        }
        self.assertRefusesEach(cases, HEADER, 51200000, 'a tip scatter of 200000 goals (51200000 bytes at most)')

    def test_a_folder_that_does_not_exist_is_a_failed_write(self):
        missing = os.path.join(self.tmp, 'missing', 'fig5.png')
        result = self.plot(self.csv, missing)
        self.assertRefused(result, 'cannot write %s: No such file or directory' % missing, status=1)


if __name__ == '__main__':
    import rosunit
    rosunit.unitrun('kt_inverse', 'test_kt_plot_tip_scatter', KtPlotTipScatter)
