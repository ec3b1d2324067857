#!/usr/bin/env python3
"""rviz loads the shipped configs under xvfb-run with Mesa's software renderer and keeps running for RVIZ_SECONDS
(no crash, no "Failed to load" in its output), with a roscore of its own on a free port: config/limb.rviz in a
limb's namespace (NAMESPACE, with that limb's prefixed robot_description for the RobotModel display), where every
topic of the config resolves (rviz subscribes NAMESPACE/kt/markers, kt/ik_markers, kt/goal_markers; its Publish
Point tool publishes NAMESPACE/clicked_point), and config/two_limbs.rviz (both limbs' topics). Without xvfb-run,
rviz or roscore it passes and prints why (CI machines without the GUI packages)."""
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import unittest
import xmlrpc.client

import rospkg

HERE = os.path.dirname(os.path.abspath(__file__))
LIMB_CONFIG = os.path.join(HERE, '..', '..', 'config', 'limb.rviz')
TWO_LIMBS_CONFIG = os.path.join(HERE, '..', '..', 'config', 'two_limbs.rviz')
# The limb's URDF and the script that prefixes it: kt_cosserat_sim's, where $(find kt_cosserat_sim) has them.
COSSERAT_SIM = rospkg.RosPack().get_path('kt_cosserat_sim')
LIMB_URDF = os.path.join(COSSERAT_SIM, 'scripts', 'limb_urdf.py')
URDF = os.path.join(COSSERAT_SIM, 'urdf', 'limb.urdf')
RVIZ_SECONDS = 10.0
NAMESPACE = '/left'


def free_port():
    with socket.socket() as s:
        s.bind(('localhost', 0))
        return s.getsockname()[1]


def stop(process, timeout=10.0):
    """SIGINT to the process group it leads (rviz with xvfb-run's Xvfb, roscore with rosmaster), then SIGKILL."""
    if process.poll() is not None:
        return
    for sig in (signal.SIGINT, signal.SIGKILL):
        try:
            os.killpg(process.pid, sig)
        except ProcessLookupError:
            return
        try:
            process.wait(timeout)
            return
        except subprocess.TimeoutExpired:
            pass


class RvizSmoke(unittest.TestCase):
    def test_rviz_runs_the_shipped_config_in_a_limbs_namespace(self):
        run = self.run_rviz(LIMB_CONFIG, NAMESPACE, [NAMESPACE])
        if run is None:
            return
        publishers, subscribers = run
        for topic in ('kt/markers', 'kt/ik_markers', 'kt/goal_markers'):
            self.assertIn(NAMESPACE + '/' + topic, subscribers, 'rviz does not subscribe it in its namespace')
        self.assertIn(NAMESPACE + '/clicked_point', publishers, 'the Publish Point tool is not in the namespace')

    def test_rviz_runs_the_two_limbs_config(self):
        run = self.run_rviz(TWO_LIMBS_CONFIG, '', ['/left', '/right'])
        if run is None:
            return
        publishers, subscribers = run
        for limb in ('/left', '/right'):
            for topic in ('kt/markers', 'kt/ik_markers', 'kt/goal_markers'):
                self.assertIn(limb + '/' + topic, subscribers)
        self.assertIn('/left/clicked_point', publishers)

    def run_rviz(self, config, namespace, limbs):
        """rviz on `config` in `namespace` for RVIZ_SECONDS, with each limb's robot_description; checks that it
        lives, rendered, and loaded its plugins; returns the topics it publishes and subscribes, None when skipped."""
        missing = [tool for tool in ('xvfb-run', 'rviz', 'roscore') if shutil.which(tool) is None]
        if missing:
            print('test_rviz_smoke: SKIPPED, not installed: %s' % ', '.join(missing), file=sys.stderr)
            return None
        self.assertTrue(os.path.isfile(config), config)
        port = free_port()
        master = 'http://localhost:%d' % port
        env = dict(os.environ, ROS_MASTER_URI=master, ROS_HOSTNAME='localhost', LIBGL_ALWAYS_SOFTWARE='1',
                   ROS_NAMESPACE=namespace or '/')
        with tempfile.TemporaryDirectory() as home, tempfile.TemporaryFile('w+') as log:
            env['HOME'] = home  # rviz keeps its own state under ~/.rviz: not the user's
            core = subprocess.Popen(['roscore', '-p', str(port)], env=env, stdout=subprocess.DEVNULL,
                                    stderr=subprocess.DEVNULL, start_new_session=True)
            try:
                self.wait_for_master(master)
                with xmlrpc.client.ServerProxy(master) as proxy:
                    for limb in limbs:
                        urdf = subprocess.run([sys.executable, LIMB_URDF, URDF, '--prefix', limb.strip('/')],
                                              check=True, capture_output=True, text=True).stdout
                        proxy.setParam('/test_rviz_smoke', limb + '/robot_description', urdf)
                # stdbuf: rviz's log lines reach the file as they come, even if it must be killed.
                rviz = subprocess.Popen(['xvfb-run', '-a', '-s', '-screen 0 1024x768x24', 'stdbuf', '-oL', 'rviz',
                                         '-d', config], env=env, stdout=log, stderr=subprocess.STDOUT,
                                        start_new_session=True)
                time.sleep(RVIZ_SECONDS)
                exit_code = rviz.poll()
                with xmlrpc.client.ServerProxy(master) as proxy:
                    _, _, (publishers, subscribers, _) = proxy.getSystemState('/test_rviz_smoke')
                stop(rviz)
            finally:
                stop(core)
            log.seek(0)
            output = log.read()
        print(output, file=sys.stderr)
        self.assertIsNone(exit_code, 'rviz ended after less than %g s (exit code %s):\n%s'
                          % (RVIZ_SECONDS, exit_code, output))
        self.assertIn('OpenGL device', output, 'rviz never set up its render window')
        self.assertNotIn('Failed to load', output)
        # A config rviz cannot parse is replaced by its default one without a word: its topics tell.
        by_rviz = lambda graph: {topic for topic, nodes in graph
                                 if any(n.startswith(namespace + '/rviz') for n in nodes)}
        return by_rviz(publishers), by_rviz(subscribers)

    def wait_for_master(self, uri, timeout=30.0):
        end = time.time() + timeout
        while time.time() < end:
            try:
                with xmlrpc.client.ServerProxy(uri) as master:
                    master.getSystemState('/test_rviz_smoke')
                return
            except OSError:
                time.sleep(0.2)
        self.fail('roscore did not come up at %s within %g s' % (uri, timeout))


if __name__ == '__main__':
    import rosunit
    rosunit.unitrun('kt_bringup', 'test_rviz_smoke', RvizSmoke)
