#!/usr/bin/python3
"""kt_make_model (scripts/kt_make_model) end to end on a tiny configuration: the installed folder is complete and
loadable, a second call has nothing to do, interruptions (--epochs-this-run, SIGINT of the process group as Ctrl-C
sends it, SIGTERM of the pipeline alone as kill does) resume without regenerating the dataset, changed inputs are
refused unless --force (which keeps the stages they do not affect), bad arguments are refused before anything is
written, no file of others is deleted, no symbolic link written through, the --limb input never written. No ROS
graph; the tools come from the devel space."""
import hashlib
import json
import os
import re
import shutil
import signal
import subprocess
import tempfile
import threading
import time
import unittest

import rospkg
import yaml

from built_tools import find_tool

HERE = os.path.dirname(os.path.abspath(__file__))
KT_MAKE_MODEL = os.path.join(HERE, '..', 'scripts', 'kt_make_model')
# The shipped limb: kt_cosserat_sim's, where $(find kt_cosserat_sim) has it.
LIMB_YAML = os.path.join(rospkg.RosPack().get_path('kt_cosserat_sim'), 'config', 'limb.yaml')
# A few seconds per run: 30 episodes x 20 steps, the FFNN for 3 epochs, the evaluation on 3 test episodes.
TINY_DATA = ['--config', 'ffnn', '--episodes', '30', '--steps', '20', '--eval-episodes', '3']
TINY = TINY_DATA + ['--set', 'epochs=3']
INSTALLED = ['model.ktw', 'limb.yaml', 'inverse_node.yaml', 'evaluation.md', 'fig5_ffnn.png', 'loss_history.csv',
             'loss_history.png', 'manifest.yaml', 'logs/dataset.log', 'logs/train.log', 'logs/evaluate.log',
             'logs/check.log']


def make_model(*args, timeout=300):
    return subprocess.run([KT_MAKE_MODEL] + list(args), capture_output=True, text=True, timeout=timeout)


def sha256(path):
    with open(path, 'rb') as f:
        return hashlib.sha256(f.read()).hexdigest()


def kt_dataset_runs(folder):
    """How many times kt_dataset ran for this folder: each run heads its log with '# <time>  <command>'."""
    with open(os.path.join(folder, 'logs', 'dataset.log')) as f:
        return sum(1 for line in f if line.startswith('# ') and 'kt_dataset' in line)


class KtMakeModel(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix='kt_make_model_test.')
        cls.limb = os.path.join(cls.tmp, 'limb.yaml')
        shutil.copyfile(LIMB_YAML, cls.limb)
        # Another limb: Young's modulus x 1.25.
        with open(LIMB_YAML) as f:
            text = f.read()
        stiff, count = re.subn(r'youngs_modulus: *70000\.0', 'youngs_modulus: 87500.0', text)
        assert count == 1, LIMB_YAML + ' has no "youngs_modulus: 70000.0"'
        cls.stiff_limb = os.path.join(cls.tmp, 'stiff_limb.yaml')
        with open(cls.stiff_limb, 'w') as f:
            f.write(stiff)
        # One complete folder the tests copy (a few seconds each run).
        cls.complete = os.path.join(cls.tmp, 'complete')
        cls.first = make_model('--limb', cls.limb, '--out-dir', cls.complete, *TINY)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def copy_of_complete(self, name):
        self.assertEqual(self.first.returncode, 0, self.first.stdout + self.first.stderr)
        folder = os.path.join(self.tmp, name)
        shutil.copytree(self.complete, folder)
        return folder

    def assertRun(self, result, status, *needles):
        output = result.stdout + result.stderr
        self.assertEqual(result.returncode, status, output)
        for needle in needles:
            self.assertIn(needle, output)

    def test_end_to_end_installs_a_complete_loadable_folder(self):
        self.assertRun(self.first, 0, '[1/4 dataset]', '[2/4 train] epoch 3/3', '[3/4 evaluate] done',
                       '[4/4 install]', 'model_dir:=' + self.complete)
        for name in INSTALLED:
            self.assertTrue(os.path.isfile(os.path.join(self.complete, name)), name)
        self.assertEqual(sha256(os.path.join(self.complete, 'limb.yaml')), sha256(self.limb))
        with open(os.path.join(self.complete, 'inverse_node.yaml')) as f:
            self.assertEqual(yaml.safe_load(f), {'variant': 'ffnn'})
        with open(os.path.join(self.complete, 'manifest.yaml')) as f:
            manifest = yaml.safe_load(f)
        self.assertEqual(manifest['model']['variant'], 'ffnn')
        self.assertEqual(manifest['model']['sha256'], sha256(os.path.join(self.complete, 'model.ktw')))
        self.assertEqual(manifest['dataset']['episodes'], 30)
        self.assertEqual(manifest['dataset']['steps'], 20)
        self.assertEqual(manifest['training']['epochs'], 3)
        self.assertLess(manifest['training']['test_loss'], manifest['training']['initial_test_loss'])
        closed_loop = manifest['evaluation']['closed_loop_mm']
        self.assertGreater(closed_loop['mean_distance'], 0.0)
        self.assertLess(manifest['evaluation']['refined_mm']['mean_distance'], 0.1)
        self.assertLess(manifest['check']['tip_error_mm'], 0.1)
        self.assertEqual(manifest['inputs']['dataset']['limb_sha256'], sha256(self.limb))
        # A limb without tendon friction makes no maneuvers: no experience.
        self.assertIsNone(manifest['experience'])
        self.assertFalse(os.path.exists(os.path.join(self.complete, 'maneuvers.csv')))
        # The installed model runs in kt_ik with the installed limb (what the node loads): a tip the limb reaches
        # (the dataset's, at the tensions 3 9 1 4 N of the README's example) within 0.01 mm.
        kt_ik = find_tool('kt_inverse', 'kt_ik')
        ik = subprocess.run([kt_ik, '--model', os.path.join(self.complete, 'model.ktw'), '--limb',
                             os.path.join(self.complete, 'limb.yaml')], input='0.212509 0.070823 0.177035\n',
                            capture_output=True, text=True, timeout=60)
        self.assertEqual(ik.returncode, 0, ik.stderr)
        fields = [float(v) for v in ik.stdout.split()]
        self.assertEqual(len(fields), 7, ik.stdout)
        self.assertLess(max(abs(a - b) for a, b in zip(fields[4:], (0.212509, 0.070823, 0.177035))), 1e-5)

    def test_second_call_has_nothing_to_do(self):
        folder = self.copy_of_complete('again')
        before = {name: os.stat(os.path.join(folder, name)).st_mtime_ns for name in INSTALLED}
        self.assertRun(make_model('--limb', self.limb, '--out-dir', folder, *TINY), 0, 'nothing to do')
        self.assertEqual(before, {name: os.stat(os.path.join(folder, name)).st_mtime_ns for name in INSTALLED})
        # An installed file removed: reinstalled (evaluation redone), the dataset and the training kept.
        os.remove(os.path.join(folder, 'model.ktw'))
        self.assertRun(make_model('--limb', self.limb, '--out-dir', folder, *TINY), 0, 'installing them again',
                       '[1/4 dataset] kept', '[2/4 train] kept', '[4/4 install]')
        self.assertTrue(os.path.isfile(os.path.join(folder, 'model.ktw')))
        self.assertEqual(kt_dataset_runs(folder), 1)

    def test_resume_after_epochs_this_run(self):
        folder = os.path.join(self.tmp, 'paused')
        args = ['--limb', self.limb, '--out-dir', folder] + TINY_DATA + ['--set', 'epochs=4']
        self.assertRun(make_model(*(args + ['--epochs-this-run', '2'])), 3, 'stopped after epoch 2 of 4')
        self.assertFalse(os.path.exists(os.path.join(folder, 'manifest.yaml')))
        dataset = os.path.join(folder, 'work', 'dataset.h5')
        inode = os.stat(dataset).st_ino, os.stat(dataset).st_mtime_ns
        self.assertRun(make_model(*args), 0, '[1/4 dataset] kept', 'resumed from', 'after epoch 2',
                       '[2/4 train] epoch 4/4')
        self.assertEqual(inode, (os.stat(dataset).st_ino, os.stat(dataset).st_mtime_ns))
        self.assertEqual(kt_dataset_runs(folder), 1)
        with open(os.path.join(folder, 'manifest.yaml')) as f:
            self.assertEqual(yaml.safe_load(f)['training']['epochs'], 4)

    def start_and_stop(self, args, ready, stop):
        """Starts kt_make_model in a process group of its own (as a shell runs a command), calls stop(process) once
        ready(output so far) holds, returns (exit status, output)."""
        proc = subprocess.Popen([KT_MAKE_MODEL] + args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                start_new_session=True)
        output = []
        reader = threading.Thread(target=lambda: output.extend(proc.stdout), daemon=True)
        reader.start()
        try:
            deadline = time.monotonic() + 120
            while not ready(''.join(output)):
                self.assertIsNone(proc.poll(), 'kt_make_model ended before it was stopped:\n' + ''.join(output))
                self.assertLess(time.monotonic(), deadline, ''.join(output))
                time.sleep(0.01)
            stop(proc)
            status = proc.wait(timeout=120)
            reader.join(timeout=10)
            return status, ''.join(output)
        finally:
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()

    def test_resume_after_sigint_and_kill(self):
        folder = os.path.join(self.tmp, 'interrupted')
        checkpoint = os.path.join(folder, 'work', 'train', 'checkpoint.pt')
        # 150 short epochs (tens of ms each with the checkpoint and the plot): the training still runs when the
        # signal comes, which each time waits for an event of the run, not for a time.
        args = ['--limb', self.limb, '--out-dir', folder] + TINY_DATA + ['--set', 'epochs=150']
        # Ctrl-C (SIGINT to the process group) once the first epoch is checkpointed.
        status, output = self.start_and_stop(args, lambda out: os.path.exists(checkpoint),
                                             lambda p: os.killpg(p.pid, signal.SIGINT))
        self.assertEqual(status, 130, output)
        self.assertIn('interrupted (SIGINT) in stage train', output)
        # kill (SIGTERM of kt_make_model alone) once the resumed training runs: it ends kt_train too.
        status, output = self.start_and_stop(
            args, lambda out: re.search(r'resumed from .*\n(.*\n)*.*\[2/4 train\] epoch [1-9]', out),
            lambda p: p.send_signal(signal.SIGTERM))
        self.assertEqual(status, 143, output)
        self.assertIn('[1/4 dataset] kept', output)
        self.assertIn('interrupted (SIGTERM) in stage train', output)
        with open(os.path.join(folder, 'work', 'state.json')) as f:
            self.assertNotIn('train', json.load(f)['done'])
        # The last call finishes the run; the training continued from a checkpoint each time.
        self.assertRun(make_model(*args), 0, '[1/4 dataset] kept', 'resumed from', '[2/4 train] epoch 150/150')
        with open(os.path.join(folder, 'logs', 'train.log')) as f:
            self.assertEqual(len(re.findall(r'^resumed from .* after epoch [1-9]', f.read(), re.M)), 2)
        self.assertEqual(kt_dataset_runs(folder), 1)
        with open(os.path.join(folder, 'manifest.yaml')) as f:
            self.assertEqual(yaml.safe_load(f)['training']['epochs'], 150)

    def test_interrupted_force_run_deletes_nothing_of_others(self):
        """--force into a folder holding other files, SIGINT (Ctrl-C) as the dataset stage and as the training stage
        start their tool: the folder is as it was but for the run's work/ and logs/; the next call finishes and
        installs its files beside the others."""
        theirs = {'limb.yaml': 'their limb\n', 'evaluation.md': 'their notes\n', 'notes.txt': 'mine\n'}
        # The default 1000 episodes and 150 short epochs: the stage still runs when the signal comes.
        for stage, options in (('dataset', ['--config', 'ffnn']), ('train', TINY_DATA + ['--set', 'epochs=150'])):
            folder = os.path.join(self.tmp, 'foreign_' + stage)
            os.makedirs(folder)
            for name, text in theirs.items():
                with open(os.path.join(folder, name), 'w') as f:
                    f.write(text)
            status, output = self.start_and_stop(['--limb', self.limb, '--out-dir', folder, '--force'] + options,
                                                 lambda out: re.search(r'\[\d/4 %s\] kt_' % stage, out),
                                                 lambda p: os.killpg(p.pid, signal.SIGINT))
            self.assertEqual(status, 130, output)
            self.assertIn('interrupted (SIGINT) in stage ' + stage, output)
            self.assertEqual(sorted(os.listdir(folder)), sorted(list(theirs) + ['logs', 'work']), stage)
            for name, text in theirs.items():
                with open(os.path.join(folder, name)) as f:
                    self.assertEqual(f.read(), text, (stage, name))
        self.assertRun(make_model('--limb', self.limb, '--out-dir', folder, *TINY), 0, '[4/4 install]')
        with open(os.path.join(folder, 'notes.txt')) as f:
            self.assertEqual(f.read(), 'mine\n')
        self.assertEqual(sha256(os.path.join(folder, 'limb.yaml')), sha256(self.limb))

    def test_install_never_writes_through_a_symbolic_link(self):
        """Links at the names of the former fixed temporaries (DIR/model.ktw.tmp, ...) are not written through; a
        link at an installed file is refused before anything is done, even with --force; then a call installs."""
        folder = self.copy_of_complete('links')
        victim = os.path.join(self.tmp, 'links_victim.txt')
        with open(victim, 'w') as f:
            f.write('precious\n')
        stale = ['model.ktw.tmp', 'limb.yaml.tmp', 'manifest.yaml.tmp', 'work/state.json.tmp']
        for name in stale:
            os.symlink(victim, os.path.join(folder, name))
        model = os.path.join(folder, 'model.ktw')
        os.remove(model)
        self.assertRun(make_model('--limb', self.limb, '--out-dir', folder, *TINY), 0, 'installing them again',
                       '[4/4 install]')
        with open(victim) as f:
            self.assertEqual(f.read(), 'precious\n')
        self.assertFalse(os.path.islink(model))
        with open(os.path.join(folder, 'manifest.yaml')) as f:
            self.assertEqual(yaml.safe_load(f)['model']['sha256'], sha256(model))
        for name in stale:
            self.assertTrue(os.path.islink(os.path.join(folder, name)), name)
        os.remove(model)
        os.symlink(victim, model)
        state = os.path.join(folder, 'work', 'state.json')
        with open(state) as f:
            recorded = f.read()
        self.assertRun(make_model('--limb', self.limb, '--out-dir', folder, '--force', *TINY), 1,
                       model + ' is a symbolic link; refusing')
        with open(victim) as f:
            self.assertEqual(f.read(), 'precious\n')
        with open(state) as f:
            self.assertEqual(f.read(), recorded)
        self.assertTrue(os.path.islink(model))
        os.remove(model)
        self.assertRun(make_model('--limb', self.limb, '--out-dir', folder, *TINY), 0, '[4/4 install]')
        self.assertFalse(os.path.islink(model))

    def test_never_writes_its_own_limb_input(self):
        """--limb DIR/limb.yaml (or a link to it) is the file the install writes: refused with the reason, with or
        without --tendon-friction and --force, the folder untouched; a copy of it outside the folder runs."""
        folder = self.copy_of_complete('own_limb')
        own = os.path.join(folder, 'limb.yaml')
        link = os.path.join(self.tmp, 'own_limb_link.yaml')
        os.symlink(own, link)
        state = os.path.join(folder, 'work', 'state.json')
        with open(state) as f:
            recorded = f.read()
        limb = sha256(own)
        for limb_arg in (own, link):
            for extra in (['--tendon-friction', '0.3', '--force'], []):
                self.assertRun(make_model('--limb', limb_arg, '--out-dir', folder, *(TINY + extra)), 1,
                               'is %s, which this run writes: give a copy of it outside' % own)
        self.assertEqual(sha256(own), limb)
        with open(state) as f:
            self.assertEqual(f.read(), recorded)
        copy = os.path.join(self.tmp, 'own_limb_copy.yaml')
        shutil.copyfile(own, copy)
        self.assertRun(make_model('--limb', copy, '--out-dir', folder, *TINY), 0, 'nothing to do')

    def test_changed_inputs_are_refused_unless_force(self):
        folder = self.copy_of_complete('changed')
        state = os.path.join(folder, 'work', 'state.json')
        with open(state) as f:
            recorded = f.read()
        # Another limb file: the dataset (and everything after it) would be redone.
        self.assertRun(make_model('--limb', self.stiff_limb, '--out-dir', folder, *TINY), 1,
                       'the inputs differ', 'dataset limb_sha256', '--force')
        # Another configuration key: the training would be redone.
        self.assertRun(make_model('--limb', self.limb, '--out-dir', folder, *(TINY + ['--set', 'lr=2e-3'])), 1,
                       'train set:', 'its train would be redone')
        with open(state) as f:
            self.assertEqual(f.read(), recorded)
        # --force redoes the training and keeps the dataset, whose inputs did not change.
        self.assertRun(make_model('--limb', self.limb, '--out-dir', folder, '--force', *(TINY + ['--set', 'lr=2e-3'])),
                       0, 'redoing from the train stage', '[1/4 dataset] kept', '[2/4 train] epoch 3/3')
        self.assertEqual(kt_dataset_runs(folder), 1)
        # The evaluation's inputs alone changing needs no --force: the evaluation is redone on every call.
        all_test_episodes = TINY_DATA[:-2] + ['--set', 'epochs=3', '--set', 'lr=2e-3']
        self.assertRun(make_model('--limb', self.limb, '--out-dir', folder, *all_test_episodes), 0,
                       'redoing from the evaluate stage', '[2/4 train] kept', '[3/4 evaluate] done')
        # --force with another limb: everything again, the folder's limb.yaml is the new one.
        self.assertRun(make_model('--limb', self.stiff_limb, '--out-dir', folder, '--force', *TINY), 0,
                       'redoing from the dataset stage')
        self.assertEqual(sha256(os.path.join(folder, 'limb.yaml')), sha256(self.stiff_limb))
        self.assertEqual(kt_dataset_runs(folder), 2)

    def test_trajectory_mode_and_tendon_friction(self):
        """--mode and --tendon-friction reach kt_dataset and kt_evaluate, the dataset records them, the installed
        limb.yaml is the limb file with that tendon_friction (what the node's IK model loads), the installed
        maneuvers.csv is the maneuver experience of that limb (kt_ik takes it with that limb) solved for
        --experience-goals goals of each kind, a changed --experience-goals remakes it; another mu is a changed
        dataset input."""
        import h5py
        folder = os.path.join(self.tmp, 'friction')
        args = ['--limb', self.limb, '--out-dir', folder, '--config', 'ffnn', '--episodes', '10', '--steps', '10',
                '--eval-episodes', '1', '--set', 'epochs=1', '--mode', 'walk', '--step-range', '0.2:0.5']
        self.assertRun(make_model(*(args + ['--tendon-friction', '0.1', '--experience-goals', '4'])), 0, '(walk)',
                       '[4/4 install] the maneuver experience: kt_ik solves 12 goals', '[4/4 install]')
        self.check_experience(folder, 4)
        # Another --experience-goals: installed again (the dataset and the model kept).
        self.assertRun(make_model(*(args + ['--tendon-friction', '0.1', '--experience-goals', '3'])), 0,
                       "--experience-goals 3, the installed experience's 4: installing again", '[1/4 dataset] kept',
                       'kt_ik solves 9 goals')
        self.check_experience(folder, 3)
        with h5py.File(os.path.join(folder, 'work', 'dataset.h5'), 'r') as f:
            self.assertEqual(str(f.attrs['mode']), 'walk')
            self.assertEqual(float(f.attrs['tendon_friction']), 0.1)
            self.assertEqual(set(f['mode'][:].tolist()), {1})
        with open(self.limb) as f:
            expected = yaml.safe_load(f)
        expected['tendon_friction'] = 0.1
        with open(os.path.join(folder, 'limb.yaml')) as f:
            self.assertEqual(yaml.safe_load(f), expected)
        with open(os.path.join(folder, 'manifest.yaml')) as f:
            manifest = yaml.safe_load(f)
        self.assertEqual(manifest['inputs']['dataset']['tendon_friction'], 0.1)
        self.assertEqual(manifest['inputs']['dataset']['step_range'], '0.2:0.5')
        self.assertEqual(manifest['limb']['tendon_friction'], 0.1)
        for log, needles in (('dataset.log', ['--mode walk', '--tendon-friction 0.1', '--step-range 0.2:0.5']),
                             ('evaluate.log', ['--tendon-friction 0.1'])):
            with open(os.path.join(folder, 'logs', log)) as f:
                command = next(line for line in f if line.startswith('# '))
            for needle in needles:
                self.assertIn(needle, command)
        self.assertRun(make_model(*(args + ['--tendon-friction', '0.2', '--experience-goals', '3'])), 1,
                       'dataset tendon_friction: 0.1 -> 0.2')
        # A limb file without the key gets it appended; 'uniform' is iid (what kt_dataset records for it).
        bare = os.path.join(self.tmp, 'bare_limb.yaml')
        with open(bare, 'w') as f:
            f.write('material:\n  youngs_modulus: 70000.0')
        folder = os.path.join(self.tmp, 'friction_iid')
        self.assertRun(make_model('--limb', bare, '--out-dir', folder, '--config', 'ffnn', '--episodes', '10',
                                  '--steps', '10', '--eval-episodes', '1', '--set', 'epochs=1', '--mode', 'uniform',
                                  '--tendon-friction', '0.00001', '--experience-goals', '2'), 0, '(iid)',
                                  '[4/4 install]')
        with open(os.path.join(folder, 'limb.yaml')) as f:
            self.assertEqual(f.read(), 'material:\n  youngs_modulus: 70000.0\n'
                                       'tendon_friction: 0.00001  # kt_make_model --tendon-friction\n')

    def check_experience(self, folder, goals_per_kind):
        """folder's maneuvers.csv: what the manifest records, rows of solved maneuvers, taken by kt_ik with the
        folder's limb (the install check ran kt_ik with it)."""
        path = os.path.join(folder, 'maneuvers.csv')
        with open(os.path.join(folder, 'manifest.yaml')) as f:
            experience = yaml.safe_load(f)['experience']
        with open(path) as f:
            rows = [line.split(',') for line in f if not line.startswith('#')][1:]
        self.assertEqual(experience['file'], 'maneuvers.csv')
        self.assertEqual(experience['goals_per_kind'], goals_per_kind)
        self.assertEqual(experience['goals'], 3 * goals_per_kind)
        self.assertGreater(experience['reached'], 0)
        self.assertLessEqual(experience['reached'], 3 * goals_per_kind)
        self.assertEqual(experience['maneuvers'], len(rows))
        self.assertGreater(len(rows), 0)
        self.assertTrue(all(len(row) == 8 + 3 + 24 for row in rows))
        self.assertEqual(experience['sha256'], sha256(path))
        with open(os.path.join(folder, 'logs', 'check.log')) as f:
            self.assertIn('--experience ' + path, f.read().split('# ')[-1].splitlines()[0])

    def test_bad_arguments_are_refused_before_writing(self):
        folder = os.path.join(self.tmp, 'never')
        bad_limb = os.path.join(self.tmp, 'bad_limb.yaml')
        with open(bad_limb, 'w') as f:
            f.write('material:\n  youngs_modulus: -5.0\n')
        cases = [
            ([], 'the following arguments are required: --limb, --out-dir'),
            (['--limb', self.limb], 'required: --out-dir'),
            (['--limb', os.path.join(self.tmp, 'missing.yaml'), '--out-dir', folder], 'no such file'),
            (['--limb', self.tmp, '--out-dir', folder], 'not a regular file'),
            (['--limb', bad_limb, '--out-dir', folder], 'is refused by kt_forward'),
            (['--limb', self.limb, '--out-dir', folder, '--config', 'no_such_config'], 'no such configuration'),
            (['--limb', self.limb, '--out-dir', folder, '--config', '/no/such.yaml'], 'no such file'),
            (['--limb', self.limb, '--out-dir', folder, '--episodes', '0'], '0 is not positive'),
            (['--limb', self.limb, '--out-dir', folder, '--experience-goals', '0'], '0 is not positive'),
            (['--limb', self.limb, '--out-dir', folder, '--episodes', 'many'], "'many' is not an integer"),
            (['--limb', self.limb, '--out-dir', folder, '--episodes', '2'], 'at least 3'),
            (['--limb', self.limb, '--out-dir', folder, '--steps', '1'], 'at least 2'),
            (['--limb', self.limb, '--out-dir', folder, '--seed', '-1'], 'non-negative'),
            (['--limb', self.limb, '--out-dir', folder, '--step', '0.5'], '--step is for --mode walk or mixture only'),
            (['--limb', self.limb, '--out-dir', folder, '--mode', 'walk', '--step', 'nan'], 'positive and finite'),
            (['--limb', self.limb, '--out-dir', folder, '--mode', 'reversal', '--step-range', '0.1:1'],
             '--step-range is for --mode walk or mixture only'),
            (['--limb', self.limb, '--out-dir', folder, '--mode', 'walk', '--step-range', '1:0.1'], 'expected LO:HI'),
            (['--limb', self.limb, '--out-dir', folder, '--mode', 'mixture', '--step-range', '0.1'], 'expected LO:HI'),
            (['--limb', self.limb, '--out-dir', folder, '--mode', 'walk', '--step', '0.5', '--step-range', '0.1:1'],
             'give one'),
            (['--limb', self.limb, '--out-dir', folder, '--tendon-friction', '1.5'], 'must be in [0, 1]'),
            (['--limb', self.limb, '--out-dir', folder, '--tendon-friction', 'nan'], 'must be in [0, 1]'),
            (['--limb', self.limb, '--out-dir', folder, '--set', 'epochs'], 'expected KEY=VALUE'),
            (['--limb', self.limb, '--out-dir', folder, '--mode', 'spiral'], 'invalid choice'),
            (['--limb', self.limb, '--out-dir', self.limb], 'is not a folder'),
        ]
        for args, message in cases:
            result = make_model(*args)
            self.assertEqual(result.returncode, 1, (args, result.stdout, result.stderr))
            self.assertIn(message, result.stderr, args)
            self.assertFalse(os.path.exists(folder), args)
        # A folder with other files is not taken over without --force.
        other = os.path.join(self.tmp, 'other')
        os.makedirs(other)
        with open(os.path.join(other, 'notes.txt'), 'w') as f:
            f.write('mine\n')
        self.assertRun(make_model('--limb', self.limb, '--out-dir', other, *TINY), 1, 'holds no kt_make_model run')
        self.assertEqual(os.listdir(other), ['notes.txt'])
        # With --force the run writes its files beside them, but never replaces a work/ or logs/ of someone else.
        os.makedirs(os.path.join(other, 'logs'))
        self.assertRun(make_model('--limb', self.limb, '--out-dir', other, '--force', *TINY), 1,
                       'is not a kt_make_model run')
        self.assertEqual(sorted(os.listdir(other)), ['logs', 'notes.txt'])
        os.rmdir(os.path.join(other, 'logs'))
        self.assertRun(make_model('--limb', self.limb, '--out-dir', other, '--force', *TINY), 0, '[4/4 install]')
        with open(os.path.join(other, 'notes.txt')) as f:
            self.assertEqual(f.read(), 'mine\n')
        # A bad configuration key fails the training stage (exit 2); the dataset is kept for the corrected call.
        typo = os.path.join(self.tmp, 'typo')
        self.assertRun(make_model('--limb', self.limb, '--out-dir', typo, *(TINY + ['--set', 'epochz=3'])), 2,
                       "unknown key 'epochz'", 'the finished stages are kept')
        self.assertRun(make_model('--limb', self.limb, '--out-dir', typo, *TINY), 0, 'redoing from the train stage',
                       '[1/4 dataset] kept')
        self.assertEqual(kt_dataset_runs(typo), 1)


if __name__ == '__main__':
    import rosunit
    rosunit.unitrun('kt_inverse', 'test_kt_make_model', KtMakeModel)
