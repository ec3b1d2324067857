#!/usr/bin/env python3
"""rviz loads the shipped config/limb.rviz under xvfb-run with Mesa's software renderer and keeps running for
RVIZ_SECONDS (no crash, no "Failed to load" in its output), with a roscore of its own on a free port. Without
xvfb-run, rviz or roscore it passes and prints why (CI machines without the GUI packages)."""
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

HERE = os.path.dirname(os.path.abspath(__file__))
CONFIG = os.path.join(HERE, '..', '..', 'config', 'limb.rviz')
RVIZ_SECONDS = 10.0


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
    def test_rviz_runs_the_shipped_config(self):
        missing = [tool for tool in ('xvfb-run', 'rviz', 'roscore') if shutil.which(tool) is None]
        if missing:
            print('test_rviz_smoke: SKIPPED, not installed: %s' % ', '.join(missing), file=sys.stderr)
            return
        self.assertTrue(os.path.isfile(CONFIG), CONFIG)
        port = free_port()
        master = 'http://localhost:%d' % port
        env = dict(os.environ, ROS_MASTER_URI=master, ROS_HOSTNAME='localhost', LIBGL_ALWAYS_SOFTWARE='1')
        with tempfile.TemporaryDirectory() as home, tempfile.TemporaryFile('w+') as log:
            env['HOME'] = home  # rviz keeps its own state under ~/.rviz: not the user's
            core = subprocess.Popen(['roscore', '-p', str(port)], env=env, stdout=subprocess.DEVNULL,
                                    stderr=subprocess.DEVNULL, start_new_session=True)
            try:
                self.wait_for_master(master)
                # stdbuf: rviz's log lines reach the file as they come, even if it must be killed.
                rviz = subprocess.Popen(['xvfb-run', '-a', '-s', '-screen 0 1024x768x24', 'stdbuf', '-oL', 'rviz',
                                         '-d', CONFIG], env=env, stdout=log, stderr=subprocess.STDOUT,
                                        start_new_session=True)
                time.sleep(RVIZ_SECONDS)
                exit_code = rviz.poll()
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
