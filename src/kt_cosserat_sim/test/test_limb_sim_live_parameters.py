#!/usr/bin/env python3
"""limb_sim_node's live parameters through dynamic_reconfigure's client (limb_sim_live_parameters.test)."""
import math
import threading
import unittest

import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from dynamic_reconfigure.client import Client
from geometry_msgs.msg import PoseStamped
from kt_msgs.msg import LimbState
from rosgraph_msgs.msg import Log

NODE = "/limb_sim_node"
WAIT = 30.0


class LimbSimLiveParameters(unittest.TestCase):
    def setUp(self):
        self.lock = threading.Condition()
        self.states = 0
        self.mocap = []
        self.diagnostics = None
        self.logs = []
        rospy.Subscriber("kt/limb_state", LimbState, self.on_state)
        rospy.Subscriber("kt/mocap/tip", PoseStamped, self.on_mocap)
        rospy.Subscriber("/diagnostics", DiagnosticArray, self.on_diagnostics)
        rospy.Subscriber("/rosout", Log, self.on_log)
        rospy.wait_for_message("kt/limb_state", LimbState, timeout=WAIT)
        self.client = Client(NODE, timeout=WAIT)

    def on_state(self, _):
        with self.lock:
            self.states += 1

    def on_mocap(self, msg):
        with self.lock:
            self.mocap.append((msg.pose.position.x, msg.pose.position.y, msg.pose.position.z))

    def on_diagnostics(self, msg):
        for status in msg.status:
            if status.name == NODE + ": live parameters":
                with self.lock:
                    self.diagnostics = (status.level, {kv.key: kv.value for kv in status.values})
                    self.lock.notify_all()

    def on_log(self, msg):
        with self.lock:
            self.logs.append(msg)
            self.lock.notify_all()

    def wait_for(self, condition, what):
        deadline = rospy.get_time() + WAIT
        with self.lock:
            while not condition():
                remaining = deadline - rospy.get_time()
                self.assertGreater(remaining, 0.0, "timed out waiting for " + what)
                self.lock.wait(min(remaining, 0.5))

    def states_in(self, seconds):
        with self.lock:
            self.states = 0
        rospy.sleep(seconds)
        with self.lock:
            return self.states

    def mocap_samples(self, count):
        with self.lock:
            self.mocap = []
        self.wait_for(lambda: len(self.mocap) >= count, "%d mocap samples" % count)
        with self.lock:
            return list(self.mocap)

    def diagnostic(self, key, expected):
        self.wait_for(lambda: self.diagnostics is not None and expected(self.diagnostics[1].get(key, "")),
                      "/diagnostics %s (last seen: %s)" % (key, self.diagnostics and self.diagnostics[1].get(key)))

    def test_live_parameters(self):
        config = self.client.get_configuration(timeout=WAIT)
        self.assertAlmostEqual(config["publish_rate"], 10.0)  # the launch's, not the cfg's default 20
        self.assertEqual(config["mocap_noise_std"], 0.0)
        self.diagnostic("last_reconfigure", lambda v: v == "none")
        slow = self.states_in(3.0)
        self.assertGreater(slow, 0)

        config = self.client.update_configuration({"publish_rate": 0.0})
        self.assertEqual(config["publish_rate"], 0.0)
        self.diagnostic("last_reconfigure", lambda v: v == "publish_rate 10 -> 0 Hz")
        rospy.sleep(0.5)  # a state already on its way
        self.assertEqual(self.states_in(2.0), 0, "publish_rate 0: no state without a command")

        self.client.update_configuration({"publish_rate": 50.0})
        self.assertAlmostEqual(rospy.get_param(NODE + "/publish_rate"), 50.0)
        self.diagnostic("publish_rate", lambda v: abs(float(v or "nan") - 50.0) < 1e-9)
        self.assertGreater(self.states_in(3.0), 2 * slow, "50 Hz republishes more than 10 Hz")

        # The resting limb: without noise every sample is the same point, with 1 mm they differ.
        samples = self.mocap_samples(5)
        self.assertEqual(len(set(samples)), 1)
        self.client.update_configuration({"mocap_noise_std": 0.001})
        self.assertAlmostEqual(rospy.get_param(NODE + "/mocap/noise_std"), 0.001)
        self.diagnostic("last_reconfigure", lambda v: v == "mocap_noise_std 0 -> 0.001 m")
        samples = self.mocap_samples(10)[-5:]
        self.assertEqual(len(set(samples)), 5)
        spread = max(math.dist(a, b) for a in samples for b in samples)
        self.assertLess(spread, 0.02)

        # NaN passes dynamic_reconfigure's clamping; the node refuses it and keeps 50 Hz.
        config = self.client.update_configuration({"publish_rate": float("nan")})
        self.assertAlmostEqual(config["publish_rate"], 50.0)
        self.assertAlmostEqual(rospy.get_param(NODE + "/publish_rate"), 50.0)
        self.diagnostic("last_reconfigure", lambda v: v.startswith("refused: publish_rate = nan"))
        self.assertEqual(self.diagnostics[0], DiagnosticStatus.WARN)
        self.wait_for(lambda: any(m.level == Log.WARN and "live parameters refused" in m.msg for m in self.logs),
                      "the WARN of the refusal")
        self.assertGreater(self.states_in(1.0), 0)


if __name__ == "__main__":
    rospy.init_node("test_limb_sim_live_parameters")
    rostest.rosrun("kt_cosserat_sim", "limb_sim_live_parameters", LimbSimLiveParameters)
