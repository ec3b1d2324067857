#!/usr/bin/python3
"""kt_plot_csv (scripts/kt_plot_csv): the CSV is read row by row with its line numbers, every (colour, style) pair is
one series with its colour and style, the values are scaled, bad input names the line and the column; the script
writes a PNG of the requested size and refuses (exit 1, nothing written) what it cannot draw or must not write."""
import os
import unittest

from figure_script_checks import FigureScriptChecks, load_script, png_size

# Two mu values, each up and back down: the layout of kt_cosserat_sim/docs/tendon_friction_hysteresis.csv.
LOOPS = ('mu,branch,T1,x\n'
         '0,up,0,0.6\n'
         '0,up,5,0.2\n'
         '0,down,0,0.6\r\n'
         '\n'
         '0.2,up,0,0.6\n'
         '0.2,up,5,0.25\n'
         '0.2,down,2.5,0.3\n'
         '0.2,down,0,0.6\n')


kt_plot_csv = load_script('kt_plot_csv')


def table(text):
    return kt_plot_csv.read_table(text.encode(), 'loops.csv')


def options(**given):
    o = kt_plot_csv.parse_arguments(['--csv', 'loops.csv', '--x', 'T1', '--y', 'x', '--out', 'loops.png'])
    o.update(given)
    return o


class SeriesChecks:
    """The CSV reading and the series, without a process."""

    def test_one_series_per_colour_and_style_value_scaled(self):
        t = table(LOOPS)
        columns, rows, lines = t
        self.assertEqual(7, len(rows))
        self.assertEqual(6, lines[3])  # the blank line 5 skipped, the numbering kept
        self.assertEqual('0,down,0,0.6', rows[2])  # the '\r' of line 4 dropped

        s = kt_plot_csv.series_of(t, options(y_scale=1000.0, colour_by='mu', style_by='branch'), 'loops.csv')
        self.assertEqual(4, len(s))
        self.assertEqual('mu = 0, up', s[0]['label'])
        self.assertEqual('mu = 0.2, down', s[3]['label'])
        self.assertEqual(s[0]['colour'], s[1]['colour'])
        self.assertNotEqual(s[0]['colour'], s[2]['colour'])
        self.assertEqual('line', s[2]['style'])
        self.assertEqual('line+markers', s[3]['style'])
        self.assertEqual([2.5, 0.0], s[3]['x'])
        self.assertAlmostEqual(300.0, s[3]['y'][0])

        one = kt_plot_csv.series_of(t, options(), 'loops.csv')
        self.assertEqual(1, len(one))
        self.assertEqual(7, len(one[0]['x']))
        self.assertEqual('', one[0]['label'])

    def test_bad_input_names_the_line_and_the_column(self):
        def error_of(text, **given):
            with self.assertRaises(kt_plot_csv.BadInput) as caught:
                kt_plot_csv.series_of(table(text), options(**given), 'loops.csv')
            return str(caught.exception)

        self.assertEqual("loops.csv line 3: T1 ('five') is not a finite number",
                         error_of('mu,branch,T1,x\n0,up,0,0.6\n0,up,five,1\n'))
        self.assertEqual("loops.csv line 2: x ('nan') is not a finite number", error_of('mu,branch,T1,x\n0,up,0,nan\n'))
        self.assertEqual("loops.csv line 2: x ('inf') is not a finite number", error_of('mu,branch,T1,x\n0,up,0,inf\n'))
        self.assertEqual("loops.csv: --colour-by 'friction' is not a column; the columns are mu, branch, T1, x",
                         error_of(LOOPS, colour_by='friction'))
        self.assertEqual("loops.csv line 3: x ('1e306') times its scale is not a finite number",
                         error_of('mu,branch,T1,x\n0,up,0,0.6\n0,up,1,1e306\n', y_scale=1000.0))
        self.assertEqual('loops.csv: the x values span more than a double holds',
                         error_of('mu,branch,T1,x\n0,up,0,-1e308\n0,up,1,1e308\n'))
        many = 'mu,branch,T1,x\n' + ''.join('%d,up,0,1\n' % i for i in range(kt_plot_csv.MAX_SERIES + 1))
        self.assertEqual('loops.csv line %d: more than %d series' % (kt_plot_csv.MAX_SERIES + 2, kt_plot_csv.MAX_SERIES),
                         error_of(many, colour_by='mu'))
        for text, message in (('T1,x\n' + '1,1\n' * (kt_plot_csv.MAX_ROWS + 1),
                               'loops.csv: more than %d rows' % kt_plot_csv.MAX_ROWS),
                              (',' * kt_plot_csv.MAX_COLUMNS + '\n',
                               'loops.csv line 1: %d columns, more than %d' % (kt_plot_csv.MAX_COLUMNS + 1,
                                                                              kt_plot_csv.MAX_COLUMNS))):
            with self.assertRaises(kt_plot_csv.BadInput) as caught:
                table(text)
            self.assertEqual(message, str(caught.exception))
        for text, message in (('a,b\n1,2\n3\n', 'loops.csv line 3: 1 fields, the header has 2'),
                              ('', 'loops.csv: empty (no header line)'),
                              ('a,b\n\n', 'loops.csv: no rows after the header')):
            with self.assertRaises(kt_plot_csv.BadInput) as caught:
                table(text)
            self.assertEqual(message, str(caught.exception))


class KtPlotCsv(SeriesChecks, FigureScriptChecks, unittest.TestCase):
    PROG = 'kt_plot_csv'
    REFUSED_STATUS = 1

    def setUp(self):
        super().setUp()
        self.csv = self.write('loops.csv', LOOPS)
        self.png = os.path.join(self.tmp, 'loops.png')
        self.run_args = ['--csv', self.csv, '--x', 'T1', '--y', 'x', '--colour-by', 'mu', '--style-by', 'branch',
                         '--width', '640']

    def args(self, csv, png):
        return ['--csv', csv] + self.run_args[2:] + ['--out', png]

    def test_writes_the_png_of_the_requested_size(self):
        result = self.plot(*self.run_args, '--out', self.png)
        self.assertEqual(0, result.returncode, result.stderr)
        self.assertEqual((640, 600), png_size(self.png))
        self.assertGreater(os.path.getsize(self.png), 10000)  # drawn, not an empty canvas
        self.assertEqual([], [f for f in os.listdir(self.tmp) if f.startswith('.')])  # no temporary left
        result = self.plot('--csv=' + self.csv, '--x', 'T1', '--y', 'x', '--width=333', '--height', '4000',
                           '--out', os.path.join(self.tmp, 'odd.png'))
        self.assertEqual(0, result.returncode, result.stderr)
        self.assertEqual((333, 4000), png_size(os.path.join(self.tmp, 'odd.png')))

    def test_keeps_an_existing_output_unless_forced(self):
        with open(self.png, 'w') as f:
            f.write('mine')
        self.assertRefused(self.plot(*self.run_args, '--out', self.png),
                           '%s exists (use --force to replace it)' % self.png)
        # Said before the input is read: no work is done for an output that cannot be written.
        missing = os.path.join(self.tmp, 'missing.csv')
        self.assertRefused(self.plot('--csv', missing, '--x', 'T1', '--y', 'x', '--out', self.png),
                           'exists (use --force')
        with open(self.png) as f:
            self.assertEqual('mine', f.read())
        result = self.plot(*self.run_args, '--out', self.png, '--force')
        self.assertEqual(0, result.returncode, result.stderr)
        self.assertEqual((640, 600), png_size(self.png))

    def test_never_writes_through_a_link_a_fifo_nor_onto_its_input(self):
        target = os.path.join(self.tmp, 'other.png')
        with open(target, 'w') as f:
            f.write('other')
        link = os.path.join(self.tmp, 'link.png')
        os.symlink(target, link)
        self.assertRefused(self.plot(*self.run_args, '--out', link, '--force'), 'is a symbolic link')
        with open(target) as f:
            self.assertEqual('other', f.read())
        fifo = os.path.join(self.tmp, 'fifo.png')
        os.mkfifo(fifo)
        self.assertRefused(self.plot(*self.run_args, '--out', fifo, '--force'), 'fifo.png')
        self.assertRefused(self.plot(*self.run_args, '--out', '/dev/null', '--force'), '/dev/null')
        self.assertRefused(self.plot(*self.run_args, '--out', self.csv, '--force'), 'is the input')
        with open(self.csv, newline='') as f:
            self.assertEqual(LOOPS, f.read())

    def test_refuses_bad_csv_and_writes_nothing(self):
        fifo = os.path.join(self.tmp, 'fifo.csv')
        os.mkfifo(fifo)
        nan = os.path.join(self.tmp, 'nan.csv')
        with open(nan, 'w') as f:
            f.write('mu,branch,T1,x\n0,up,0,nan\n')
        empty = os.path.join(self.tmp, 'empty.csv')
        open(empty, 'w').close()
        huge = self.sparse('huge.csv', kt_plot_csv.MAX_BYTES + 1)
        cases = {
            os.path.join(self.tmp, 'missing.csv'): 'No such file or directory',
            fifo: 'not a regular file',
            self.tmp: 'not a regular file',
            nan: "nan.csv line 2: x ('nan') is not a finite number",
            empty: 'empty.csv: empty (no header line)',
            huge: 'huge.csv: %d bytes, more than the %d of a chart' % (kt_plot_csv.MAX_BYTES + 1, kt_plot_csv.MAX_BYTES),
        }
        for csv, message in cases.items():
            with self.subTest(csv):
                self.assertRefused(self.plot('--csv', csv, '--x', 'T1', '--y', 'x', '--out', self.png), message)
                self.assertFalse(os.path.lexists(self.png))
        self.assertRefused(self.plot('--csv', self.csv, '--x', 'T1', '--y', 'tip', '--out', self.png),
                           "--y 'tip' is not a column")
        self.assertFalse(os.path.lexists(self.png))

    def test_bad_arguments(self):
        out = ['--out', self.png]
        for args, message in (([], '--csv is required'),
                              (['--csv', self.csv, '--x', 'T1'] + out, '--y is required'),
                              (self.run_args + ['--width', '50'] + out, "--width: '50' is not an integer in [200, 4000]"),
                              (self.run_args + ['--height', '1e3'] + out, "--height: '1e3' is not an integer"),
                              (self.run_args + ['--y-scale', '0'] + out, "--y-scale: '0' is not a finite non-zero"),
                              (self.run_args + ['--x-scale', 'nan'] + out, "--x-scale: 'nan' is not a finite"),
                              (self.run_args + ['--colour', 'red'] + out, "unknown option '--colour'"),
                              (self.run_args + ['extra'] + out, "unexpected argument 'extra'"),
                              (self.run_args + ['--force=yes'] + out, '--force takes no value'),
                              (self.run_args + ['--out'], '--out needs a value'),
                              (self.run_args + ['--title='] + out, '--title needs a value')):
            with self.subTest(args):
                result = self.plot(*args)
                self.assertRefused(result, message)
                self.assertIn("Try 'kt_plot_csv --help'.", result.stderr)
                self.assertFalse(os.path.lexists(self.png))
        result = self.plot('--help')
        self.assertEqual(0, result.returncode)
        self.assertTrue(result.stdout.startswith('usage: kt_plot_csv --csv FILE'), result.stdout)
        self.assertIn('--force', result.stdout)


if __name__ == '__main__':
    import rosunit
    rosunit.unitrun('kt_inverse', 'test_kt_plot_csv', KtPlotCsv)
