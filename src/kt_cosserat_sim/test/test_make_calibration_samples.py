#!/usr/bin/python3
"""make_calibration_samples (scripts/make_calibration_samples) end to end, and the writer it shares with
kt_inverse's kt_make_model (python/kt_cosserat_sim/output_file.py): a normal run writes its three files; a symbolic
link, a FIFO or an existing file (without --force) at an output's name, and its own --limb input as an output (by
name, through a link or a hard link), are refused before anything is written, the files there untouched; a run
after each refusal works. No ROS graph; kt_forward and the module come from the devel space."""
import errno
import os
import resource
import shutil
import stat
import subprocess
import tempfile
import unittest

import yaml

from kt_cosserat_sim import output_file

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.join(HERE, '..', 'scripts', 'make_calibration_samples')
OUTPUTS = ('truth.yaml', 'samples_axis.csv', 'samples_rms.csv')
SMALL = ['--samples', '5', '--max-tension', '2', '--seed', '1']


def find_kt_forward():
    from catkin.find_in_workspaces import find_in_workspaces
    found = find_in_workspaces(['libexec'], project='kt_cosserat_sim', path='kt_forward', first_match_only=True)
    if not found:
        raise RuntimeError('kt_forward is not built: build the workspace and source its devel/setup.bash')
    return found[0]


def read(path):
    with open(path, 'rb') as f:
        return f.read()


class MakeCalibrationSamples(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.kt_forward = find_kt_forward()
        cls.tmp = tempfile.mkdtemp(prefix='make_calibration_samples_test.')

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def samples(self, out_dir, *args):
        return subprocess.run([SCRIPT, '--kt-forward', self.kt_forward, '--out-dir', out_dir, *SMALL, *args],
                              capture_output=True, text=True, timeout=120)

    def assertRun(self, result, status, *needles):
        output = result.stdout + result.stderr
        self.assertEqual(result.returncode, status, output)
        for needle in needles:
            self.assertIn(needle, output)

    def assertComplete(self, out_dir):
        """The three files, no temporary beside them; truth.yaml is a limb file kt_forward reads."""
        self.assertEqual(sorted(n for n in os.listdir(out_dir) if n.startswith('.')), [])
        for name in OUTPUTS:
            self.assertTrue(stat.S_ISREG(os.lstat(os.path.join(out_dir, name)).st_mode), name)
        for name in OUTPUTS[1:]:
            with open(os.path.join(out_dir, name)) as f:
                lines = f.read().splitlines()
            self.assertEqual(lines[1], 'T1,T2,T3,T4,x,y,z')
            self.assertEqual(len(lines), 2 + 5)
        truth = os.path.join(out_dir, 'truth.yaml')
        with open(truth) as f:
            self.assertIn('youngs_modulus', yaml.safe_load(f)['material'])
        forward = subprocess.run([self.kt_forward, '--limb', truth], input='1 0 0 0\n', capture_output=True,
                                 text=True, timeout=60)
        self.assertEqual(forward.returncode, 0, forward.stderr)

    def test_writes_its_files(self):
        out_dir = os.path.join(self.tmp, 'new', 'folder')
        self.assertRun(self.samples(out_dir), 0, 'samples_axis.csv: per-axis sigma', 'true limb: ')
        self.assertComplete(out_dir)

    def test_symbolic_link_at_an_output_is_refused(self):
        """Not written through, not replaced, even with --force: the link and its victim stay as they were, and
        nothing else is written (the check comes before the work); without the link a run works."""
        victim = os.path.join(self.tmp, 'victim.txt')
        with open(victim, 'w') as f:
            f.write('precious\n')
        for name in OUTPUTS:
            out_dir = os.path.join(self.tmp, 'link_' + name)
            os.makedirs(out_dir)
            link = os.path.join(out_dir, name)
            os.symlink(victim, link)
            for extra in ([], ['--force']):
                self.assertRun(self.samples(out_dir, *extra), 1,
                               link + ' is a symbolic link; refusing to write through it')
                self.assertEqual(read(victim), b'precious\n')
                self.assertTrue(os.path.islink(link))
                self.assertEqual(os.listdir(out_dir), [name])
            os.remove(link)
            self.assertRun(self.samples(out_dir), 0, 'true limb: ')
            self.assertComplete(out_dir)
            self.assertEqual(read(victim), b'precious\n')
        dangling = os.path.join(self.tmp, 'dangling')
        os.makedirs(dangling)
        os.symlink(os.path.join(self.tmp, 'nowhere.yaml'), os.path.join(dangling, 'truth.yaml'))
        self.assertRun(self.samples(dangling, '--force'), 1, 'is a symbolic link')
        self.assertFalse(os.path.lexists(os.path.join(self.tmp, 'nowhere.yaml')))

    def test_its_own_limb_input_is_refused(self):
        """--limb DIR/truth.yaml with --out-dir DIR (by name, through a link, through a hard link): refused even
        with --force, the file unchanged; a copy of it as --limb runs."""
        out_dir = os.path.join(self.tmp, 'own_limb')
        self.assertRun(self.samples(out_dir), 0)
        truth = os.path.join(out_dir, 'truth.yaml')
        before = read(truth)
        link = os.path.join(self.tmp, 'own_limb_link.yaml')
        os.symlink(truth, link)
        hard = os.path.join(self.tmp, 'own_limb_hard.yaml')
        os.link(truth, hard)
        for limb in (truth, link, hard):
            self.assertRun(self.samples(out_dir, '--limb', limb, '--force', '--youngs-scale', '2'), 1,
                           truth + ' is the input ' + limb + '; refusing to overwrite it')
            self.assertEqual(read(truth), before)
            self.assertEqual(os.stat(truth).st_nlink, 2)  # still the hard link's file, not a new one
        copy = os.path.join(self.tmp, 'own_limb_copy.yaml')
        shutil.copyfile(truth, copy)
        self.assertRun(self.samples(out_dir, '--limb', copy, '--force', '--youngs-scale', '2'), 0)
        self.assertComplete(out_dir)
        self.assertNotEqual(read(truth), before)
        self.assertEqual(read(hard), before)

    def test_existing_outputs_need_force(self):
        out_dir = os.path.join(self.tmp, 'existing')
        self.assertRun(self.samples(out_dir), 0)
        truth = os.path.join(out_dir, 'truth.yaml')
        inode = os.stat(truth).st_ino
        self.assertRun(self.samples(out_dir, '--youngs-scale', '2'), 1, truth + ' exists (use --force to replace it)')
        self.assertEqual(os.stat(truth).st_ino, inode)
        self.assertRun(self.samples(out_dir, '--youngs-scale', '2', '--force'), 0)
        self.assertNotEqual(os.stat(truth).st_ino, inode)  # replaced by a new file, renamed onto the name
        self.assertComplete(out_dir)

    def test_fifo_at_an_output_is_refused_without_blocking(self):
        out_dir = os.path.join(self.tmp, 'fifo')
        os.makedirs(out_dir)
        fifo = os.path.join(out_dir, 'samples_rms.csv')
        os.mkfifo(fifo)
        self.assertRun(self.samples(out_dir, '--force'), 1, fifo + ' is a FIFO, not a regular file; refusing')
        self.assertTrue(stat.S_ISFIFO(os.lstat(fifo).st_mode))
        self.assertEqual(os.listdir(out_dir), ['samples_rms.csv'])


class OutputFile(unittest.TestCase):
    """The writer's rules on their own (those make_calibration_samples cannot reach from its command line)."""

    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix='output_file_test.')

    def tearDown(self):
        shutil.rmtree(self.tmp, ignore_errors=True)

    def test_a_device_is_refused_even_with_force(self):
        self.assertEqual(output_file.output_problem('/dev/null', force=True),
                         '/dev/null is a character device, not a regular file; refusing to replace it')
        with self.assertRaises(output_file.Refused):
            output_file.write_text('/dev/null', 'x', force=True)
        self.assertTrue(stat.S_ISCHR(os.lstat('/dev/null').st_mode))

    def test_two_outputs_that_are_one_file_are_refused(self):
        a, b = os.path.join(self.tmp, 'a'), os.path.join(self.tmp, 'b')
        self.assertIn('are the same file', output_file.output_problem(a, other_outputs=[a]))
        output_file.write_text(a, 'a\n')
        os.link(a, b)
        self.assertEqual(output_file.output_problem(b, force=True, other_outputs=[a]),
                         'the outputs %s and %s are the same file; give each output its own file' % (b, a))

    def test_a_failed_write_leaves_the_old_file_and_no_temporary(self):
        path = os.path.join(self.tmp, 'f.txt')
        output_file.write_text(path, 'old\n')
        self.assertEqual(stat.S_IMODE(os.stat(path).st_mode), 0o666 & ~current_umask())

        def fail(f):
            f.write(b'partial')
            raise KeyboardInterrupt  # as a signal's exception would

        with self.assertRaises(KeyboardInterrupt):
            output_file.write_file(path, fail, force=True)
        self.assertEqual(read(path), b'old\n')
        self.assertEqual(os.listdir(self.tmp), ['f.txt'])

    def test_a_file_too_large_is_an_error_naming_it_and_keeps_the_old_file(self):
        path = os.path.join(self.tmp, 'big.csv')
        output_file.write_text(path, 'old\n')
        limit = resource.getrlimit(resource.RLIMIT_FSIZE)
        resource.setrlimit(resource.RLIMIT_FSIZE, (4096, limit[1]))  # `ulimit -f 4`: EFBIG, SIGXFSZ ignored
        try:
            with self.assertRaises(OSError) as raised:
                output_file.write_text(path, 'x' * 10000, force=True)
        finally:
            resource.setrlimit(resource.RLIMIT_FSIZE, limit)
        self.assertEqual((raised.exception.errno, raised.exception.filename), (errno.EFBIG, path))
        self.assertEqual(read(path), b'old\n')
        self.assertEqual(os.listdir(self.tmp), ['big.csv'])

    def test_a_copy_onto_its_source_is_refused(self):
        path = os.path.join(self.tmp, 'f.txt')
        output_file.write_text(path, 'mine\n')
        with self.assertRaisesRegex(output_file.Refused, 'is the input'):
            output_file.copy_file(path, path, force=True)
        self.assertEqual(read(path), b'mine\n')


def current_umask():
    umask = os.umask(0)
    os.umask(umask)
    return umask


if __name__ == '__main__':
    import rosunit
    rosunit.unitrun('kt_cosserat_sim', 'test_make_calibration_samples', '__main__')
