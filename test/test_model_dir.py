#!/usr/bin/python3
"""`bringup.launch model_dir:=DIR` with a folder kt_make_model installed (a tiny FFNN for a limb with Young's modulus
x 1.25): the parameters it sets (roslaunch --dump-params: the model file, its variant, DIR/limb.yaml as the IK model
and the simulated limb unless limb:= is given), then the launch itself on a master of its own: kt_inverse_node
reports the folder's model in its diagnostics, finds it trained for the folder's limb, and reaches a goal of that
limb."""
import os
import re
import shutil
import signal
import socket
import subprocess
import tempfile
import time
import unittest

import h5py
import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
KT_MAKE_MODEL = os.path.join(REPO, 'src', 'kt_inverse', 'scripts', 'kt_make_model')
LIMB_YAML = os.path.join(REPO, 'src', 'kt_cosserat_sim', 'config', 'limb.yaml')
STIFF_E = 87500.0
DIAGNOSTIC_NAME = '/kt_inverse_node: inverse kinematics'
MODEL_LIMB_DIAGNOSTIC = '/kt_inverse_node: model limb'


def free_port():
    with socket.socket() as s:
        s.bind(('localhost', 0))
        return s.getsockname()[1]


class ModelDir(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix='kt_model_dir_test.')
        with open(LIMB_YAML) as f:
            stiff, count = re.subn(r'youngs_modulus: *70000\.0', 'youngs_modulus: %.1f' % STIFF_E, f.read())
        assert count == 1, 'config/limb.yaml has no "youngs_modulus: 70000.0"'
        cls.limb = os.path.join(cls.tmp, 'stiff_limb.yaml')
        with open(cls.limb, 'w') as f:
            f.write(stiff)
        cls.dir = os.path.join(cls.tmp, 'model')
        tiny = ['--config', 'ffnn', '--episodes', '30', '--steps', '20', '--set', 'epochs=3', '--eval-episodes', '2']
        cls.made = subprocess.run([KT_MAKE_MODEL, '--limb', cls.limb, '--out-dir', cls.dir] + tiny,
                                  capture_output=True, text=True, timeout=300)
        # The stiff limb with tendon friction: the folder holds its maneuver experience too.
        cls.friction_dir = os.path.join(cls.tmp, 'friction_model')
        cls.made_friction = subprocess.run([KT_MAKE_MODEL, '--limb', cls.limb, '--out-dir', cls.friction_dir,
                                            '--tendon-friction', '0.2', '--experience-goals', '4'] + tiny,
                                           capture_output=True, text=True, timeout=300)
        os.environ['ROS_HOME'] = os.path.join(cls.tmp, 'ros_home')

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def setUp(self):
        for made in (self.made, self.made_friction):
            self.assertEqual(made.returncode, 0, made.stdout + made.stderr)

    def dump_params(self, *args, launch='bringup.launch'):
        out = subprocess.run(['roslaunch', '--dump-params', 'kt_bringup', launch] + list(args),
                             capture_output=True, text=True, timeout=60)
        self.assertEqual(out.returncode, 0, out.stderr)
        return yaml.safe_load(out.stdout)

    def youngs_modulus(self, params, node):
        # The launch files pass the limb file's text (limb_yaml), which the nodes read with the tools' reader.
        key = '/kt_inverse_node/model/limb_yaml' if node == 'kt_inverse_node' else '/limb_sim_node/limb_yaml'
        self.assertIn(key, params)
        return yaml.safe_load(params[key])['material']['youngs_modulus']

    def test_parameters_of_model_dir(self):
        params = self.dump_params('model_dir:=' + self.dir)
        self.assertEqual(params['/kt_inverse_node/model_file'], os.path.join(self.dir, 'model.ktw'))
        self.assertEqual(params['/kt_inverse_node/variant'], 'ffnn')
        self.assertEqual(self.youngs_modulus(params, 'kt_inverse_node'), STIFF_E)
        self.assertEqual(self.youngs_modulus(params, 'limb_sim_node'), STIFF_E)
        # The folder's maneuver experience goes with its limb (the node reads it for a limb with friction only).
        experience = os.path.join(self.dir, 'maneuvers.csv')
        self.assertEqual(params['/kt_inverse_node/maneuver_experience'], experience)
        # limb:= wins over the folder's limb for the IK model (and the simulated limb), and the folder's experience
        # is not that limb's: the config's (the shipped lookup).
        params = self.dump_params('model_dir:=' + self.dir, 'limb:=' + LIMB_YAML)
        self.assertEqual(params['/kt_inverse_node/model_file'], os.path.join(self.dir, 'model.ktw'))
        self.assertEqual(self.youngs_modulus(params, 'kt_inverse_node'), 70000.0)
        self.assertEqual(params['/kt_inverse_node/maneuver_experience'], '')
        # Without model_dir: the shipped model of the variant, config/limb.yaml.
        params = self.dump_params()
        self.assertEqual(params['/kt_inverse_node/variant'], 'stream')
        self.assertEqual(self.youngs_modulus(params, 'kt_inverse_node'), 70000.0)
        # model:= a shipped model's name (the node resolves it and runs its file's variant) or a file, on both
        # launch files; on real_limb.launch it wins over model_dir's model.ktw as on bringup.launch.
        for launch in ('bringup.launch', 'real_limb.launch'):
            params = self.dump_params('model:=ffnn_mixture_mu02', launch=launch)
            self.assertEqual(params['/kt_inverse_node/model_file'], 'ffnn_mixture_mu02', launch)
            params = self.dump_params('model_dir:=' + self.dir, 'model:=kt_stream', launch=launch)
            self.assertEqual(params['/kt_inverse_node/model_file'], 'kt_stream', launch)
            self.assertEqual(self.youngs_modulus(params, 'kt_inverse_node'), STIFF_E, launch)
            self.assertEqual(params['/kt_inverse_node/maneuver_experience'], experience, launch)
        params = self.dump_params('model_dir:=' + self.dir, launch='bringup_nodelet.launch')
        self.assertEqual(params['/kt_inverse_node/maneuver_experience'], experience)
        self.assertEqual(self.dump_params(launch='real_limb.launch')['/kt_inverse_node/model_file'], '')

    def test_node_runs_the_installed_model(self):
        self.run_bringup(self.dir, 'launch.log', lambda env, _launch: self.check_running_node(env, self.dir))

    def test_node_starts_from_the_folders_maneuver_experience(self):
        """A folder of a limb with friction: the node reads its maneuvers.csv (the note it logs) and runs on."""
        with open(os.path.join(self.friction_dir, 'manifest.yaml')) as f:
            maneuvers = yaml.safe_load(f)['experience']['maneuvers']
        note = 'maneuver experience %s/maneuvers.csv: %d solved maneuvers of this limb' % (self.friction_dir,
                                                                                           maneuvers)
        log_path = os.path.join(self.tmp, 'launch_friction.log')

        def noted(_env, launch):
            deadline = time.monotonic() + 60
            while True:
                with open(log_path) as f:
                    if note in f.read():
                        break
                self.assertIsNone(launch.poll(), 'the launch ended before the note')
                self.assertLess(time.monotonic(), deadline, 'no note "%s"' % note)
                time.sleep(0.2)
            time.sleep(2.0)
            self.assertIsNone(launch.poll(), 'the launch ended after the note (the node is required)')

        self.run_bringup(self.friction_dir, 'launch_friction.log', noted)

    def run_bringup(self, folder, log_name, check):
        """bringup.launch model_dir:=folder on a master of its own while check(env, launch) runs; the launch's
        output."""
        port = free_port()
        # The nodes' lines reach the log as they are logged (rosconsole buffers a stdout that is a file).
        env = dict(os.environ, ROS_MASTER_URI='http://localhost:%d' % port, ROS_HOSTNAME='localhost',
                   ROSCONSOLE_STDOUT_LINE_BUFFERED='1')
        log_path = os.path.join(self.tmp, log_name)
        log = open(log_path, 'w')
        launch = subprocess.Popen(['roslaunch', '-p', str(port), 'kt_bringup', 'bringup.launch',
                                   'model_dir:=' + folder], stdout=log, stderr=subprocess.STDOUT, env=env,
                                  start_new_session=True)
        try:
            check(env, launch)
        finally:
            os.killpg(launch.pid, signal.SIGINT)
            try:
                launch.wait(timeout=30)
            except subprocess.TimeoutExpired:
                os.killpg(launch.pid, signal.SIGKILL)
                launch.wait()
            log.close()
        with open(log_path) as f:
            return f.read()

    def check_running_node(self, env, folder):
        os.environ.update(ROS_MASTER_URI=env['ROS_MASTER_URI'], ROS_HOSTNAME='localhost')
        import rospy
        from diagnostic_msgs.msg import DiagnosticArray
        from geometry_msgs.msg import PointStamped
        from kt_msgs.msg import IkResult
        deadline = time.monotonic() + 60
        while True:  # the master roslaunch starts
            try:
                rospy.get_master().getPid()
                break
            except Exception:
                self.assertLess(time.monotonic(), deadline, 'no master on %s' % env['ROS_MASTER_URI'])
                time.sleep(0.2)
        rospy.init_node('test_model_dir', anonymous=True, disable_signals=True)
        reports, limb_reports, results = [], [], []
        rospy.Subscriber('/diagnostics', DiagnosticArray,
                         lambda m: (reports.extend(s for s in m.status if s.name == DIAGNOSTIC_NAME),
                                    limb_reports.extend(s for s in m.status if s.name == MODEL_LIMB_DIAGNOSTIC)))
        rospy.Subscriber('/kt/ik_result', IkResult, results.append)
        goal_pub = rospy.Publisher('/kt/goal', PointStamped, queue_size=1)

        def wait_for(condition, what, timeout=60):
            end = time.monotonic() + timeout
            while not condition():
                self.assertLess(time.monotonic(), end, what)
                time.sleep(0.05)

        def ready():
            for status in list(reports):
                values = {v.key: v.value for v in status.values}
                if values.get('model_file') == os.path.join(folder, 'model.ktw') and 'no limb state' not in (
                        status.message):
                    self.assertEqual(values.get('variant'), 'ffnn')
                    return goal_pub.get_num_connections() > 0
            return False

        wait_for(ready, 'kt_inverse_node with %s/model.ktw and a limb state' % folder)
        # The model records the limb it was trained for (kt_dataset -> kt_train), the folder's: no mismatch.
        wait_for(lambda: limb_reports, 'the model limb diagnostics')
        self.assertEqual(limb_reports[-1].level, 0, limb_reports[-1].message)
        self.assertIn("was trained for the IK model's limb", limb_reports[-1].message)
        # A tip of the stiff limb (its dataset's test split): reached by the node on the simulated stiff limb.
        with h5py.File(os.path.join(folder, 'work', 'dataset.h5'), 'r') as f:
            episode = list(f['split'][:]).index(1)
            tip = f['tip_position'][episode, 3, :]
        goal = PointStamped()
        goal.header.frame_id = 'limb_base'
        goal.header.stamp = rospy.Time.now()
        goal.point.x, goal.point.y, goal.point.z = (float(v) for v in tip)
        goal_pub.publish(goal)
        wait_for(lambda: results, 'an IkResult for the goal')
        self.assertEqual(results[0].status, IkResult.REACHED, results[0].message)
        self.assertLess(results[0].error, 0.002)
        rospy.signal_shutdown('done')


if __name__ == '__main__':
    import rosunit
    rosunit.unitrun('kt_soft_limb', 'test_model_dir', ModelDir)
