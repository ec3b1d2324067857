"""What the tests of kt_inverse's figure scripts (scripts/kt_plot_*) share: running a script in a temporary folder,
reading a PNG's size, and the checks every script passes (FigureScriptChecks) or every script of the command line
CSV PNG does (CsvPngChecks). The tests import it from their own folder (kt_add_pyunit runs them by path)."""
import importlib.machinery
import importlib.util
import os
import shutil
import struct
import subprocess
import sys
import tempfile

SCRIPTS = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'scripts')
PNG_SIGNATURE = b'\x89PNG\r\n\x1a\n'


def load_script(name):
    """The script scripts/<name> as a module; its folder is put on sys.path for the figure_tool it imports."""
    if SCRIPTS not in sys.path:
        sys.path.insert(0, SCRIPTS)
    loader = importlib.machinery.SourceFileLoader(name, os.path.join(SCRIPTS, name))
    module = importlib.util.module_from_spec(importlib.util.spec_from_loader(name, loader))
    loader.exec_module(module)
    return module


def png_size(path):
    """(width, height) of a PNG's IHDR chunk, after checking the signature."""
    with open(path, 'rb') as f:
        head = f.read(24)
    if head[:8] != PNG_SIGNATURE or head[12:16] != b'IHDR':
        raise AssertionError('%s is not a PNG: %r' % (path, head))
    return struct.unpack('>II', head[16:24])


class FigureScriptChecks:
    """A test case of the script PROG (mixed into a unittest.TestCase): a temporary folder self.tmp, self.plot() to
    run the script, and the check without matplotlib. The case sets PROG, REFUSED_STATUS (the exit status of a
    refused input or output) and args(csv, png), the command line that draws csv into png; its setUp sets self.csv
    and self.png."""
    PROG = ''
    REFUSED_STATUS = 2

    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix=self.PROG + '_test.')

    def tearDown(self):
        shutil.rmtree(self.tmp, ignore_errors=True)

    def write(self, name, text):
        path = os.path.join(self.tmp, name)
        with open(path, 'w', newline='') as f:
            f.write(text)
        return path

    def sparse(self, name, size):
        """A file self.tmp/name of size zero bytes that take no disk."""
        path = os.path.join(self.tmp, name)
        with open(path, 'w') as f:
            f.truncate(size)
        return path

    def plot(self, *args, env=None):
        return subprocess.run([os.path.join(SCRIPTS, self.PROG)] + list(args), capture_output=True, text=True,
                              timeout=120, env=env)

    def assertRefused(self, result, message, status=None):
        self.assertEqual(result.returncode, self.REFUSED_STATUS if status is None else status, result.stderr)
        self.assertIn(message, result.stderr)
        self.assertTrue(result.stderr.startswith(self.PROG + ': '), result.stderr)

    def test_without_matplotlib_says_so_and_writes_nothing(self):
        fake = os.path.join(self.tmp, 'fake')
        os.makedirs(os.path.join(fake, 'matplotlib'))
        with open(os.path.join(fake, 'matplotlib', '__init__.py'), 'w') as f:
            f.write('raise ImportError("No module named \'matplotlib\'")\n')
        env = dict(os.environ)
        env['PYTHONPATH'] = fake + os.pathsep + env.get('PYTHONPATH', '')
        result = self.plot(*self.args(self.csv, self.png), env=env)
        self.assertRefused(result, "cannot import matplotlib (Debian's python3-matplotlib)", status=1)
        self.assertFalse(os.path.lexists(self.png))


class CsvPngChecks(FigureScriptChecks):
    """FigureScriptChecks of a script run as PROG [--force] CSV PNG, whose figure is SIZE pixels: self.csv holds
    CSV_TEXT, self.png is not there yet."""
    CSV_NAME, CSV_TEXT, PNG_NAME, SIZE = '', '', '', (0, 0)

    def setUp(self):
        super().setUp()
        self.csv = self.write(self.CSV_NAME, self.CSV_TEXT)
        self.png = os.path.join(self.tmp, self.PNG_NAME)

    def args(self, csv, png):
        return [csv, png]

    def assertRefusesEach(self, cases, header, max_bytes, limit):
        """Each case, name: (text, message), refused with message and nothing written, the CSV self.tmp/name written
        with text first; also a missing CSV, a FIFO, a folder, header then bytes that are not UTF-8, and a file of
        max_bytes + 1 bytes (the message says more than limit)."""
        os.mkfifo(os.path.join(self.tmp, 'fifo.csv'))
        with open(os.path.join(self.tmp, 'binary.csv'), 'wb') as f:
            f.write(header.encode() + b'\xff\xfe\x00\x01\n')
        self.sparse('huge.csv', max_bytes + 1)
        cases = dict(cases)
        cases.update({
            'missing.csv': (None, 'cannot read %s: No such file or directory' % os.path.join(self.tmp, 'missing.csv')),
            'fifo.csv': (None, 'fifo.csv is not a regular file'),
            'binary.csv': (None, 'binary.csv: malformed CSV'),
            'huge.csv': (None, 'huge.csv: %d bytes, more than %s' % (max_bytes + 1, limit)),
        })
        for name, (text, message) in cases.items():
            path = os.path.join(self.tmp, name) if text is None else self.write(name, text)
            with self.subTest(name):
                self.assertRefused(self.plot(path, self.png), message)
                self.assertFalse(os.path.lexists(self.png))
        self.assertRefused(self.plot(self.tmp, self.png), 'is not a regular file')

    def test_keeps_an_existing_output_unless_forced(self):
        existing = self.write('old.png', 'mine')
        self.assertRefused(self.plot(self.csv, existing), '%s exists (use --force to replace it)' % existing)
        with open(existing) as f:
            self.assertEqual(f.read(), 'mine')
        result = self.plot('--force', self.csv, existing)
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertEqual(png_size(existing), self.SIZE)

    def test_never_writes_through_a_link_nor_onto_its_input(self):
        target = self.write('other.png', 'other')
        link = os.path.join(self.tmp, 'link.png')
        os.symlink(target, link)
        self.assertRefused(self.plot('--force', self.csv, link), 'is a symbolic link')
        with open(target) as f:
            self.assertEqual(f.read(), 'other')
        self.assertRefused(self.plot('--force', self.csv, self.csv), 'is the input')
        with open(self.csv, newline='') as f:
            self.assertEqual(f.read(), self.CSV_TEXT)

    def test_bad_arguments(self):
        self.assertEqual(self.plot().returncode, 2)
        self.assertEqual(self.plot(self.csv, self.png, '--colour', 'red').returncode, 2)
        self.assertFalse(os.path.lexists(self.png))
