#!/usr/bin/env python3
"""kt_inverse_node's live parameters through dynamic_reconfigure's client (inverse_node_live_parameters.test)."""
import threading
import unittest

import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray
from dynamic_reconfigure.client import Client
from geometry_msgs.msg import PointStamped
from kt_msgs.msg import IkResult, LimbState
from rosgraph_msgs.msg import Log

NODE = "/kt_inverse_node"
# Tips of the node's IK model (the default limb) for known tensions: off the simulated (stiffer) limb's own tips by
# millimetres, so that a goal's first command misses it by more than the tolerance of 0.5 mm.
GOALS = [(0.212509, 0.070823, 0.177035), (0.540994, 0.123904, 0.123913), (0.197081, -0.181597, -0.051888),
         (0.239847, -0.104260, 0.208514), (0.218919, 0.165177, -0.123885)]
WAIT = 60.0


class LiveParameters(unittest.TestCase):
    def setUp(self):
        self.lock = threading.Condition()
        self.results = {}
        self.diagnostics = None
        self.logs = []
        rospy.Subscriber("kt/ik_result", IkResult, self.on_result)
        rospy.Subscriber("/diagnostics", DiagnosticArray, self.on_diagnostics)
        rospy.Subscriber("/rosout", Log, self.on_log)
        self.goal_pub = rospy.Publisher("kt/goal", PointStamped, queue_size=10)
        rospy.wait_for_message("kt/limb_state", LimbState, timeout=WAIT)
        self.client = Client(NODE, timeout=WAIT)
        self.stamp = 0

    def on_result(self, msg):
        with self.lock:
            self.results[msg.header.stamp.to_nsec()] = msg
            self.lock.notify_all()

    def on_diagnostics(self, msg):
        for status in msg.status:
            if status.name == NODE + ": inverse kinematics" or status.name == "kt_inverse_node: inverse kinematics":
                with self.lock:
                    self.diagnostics = {kv.key: kv.value for kv in status.values}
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

    def reach(self, goal):
        """Sends a goal (its own stamp) and returns its kt/ik_result."""
        self.stamp += 1
        msg = PointStamped()
        msg.header.frame_id = "limb_base"
        msg.header.stamp = rospy.Time(1000 + self.stamp)
        msg.point.x, msg.point.y, msg.point.z = goal
        while self.goal_pub.get_num_connections() == 0:
            rospy.sleep(0.05)
        self.goal_pub.publish(msg)
        key = msg.header.stamp.to_nsec()
        self.wait_for(lambda: key in self.results, "the result of goal %s" % (goal,))
        return self.results[key]

    def diagnostic(self, key, expected):
        self.wait_for(lambda: self.diagnostics is not None and expected(self.diagnostics.get(key, "")),
                      "/diagnostics %s (last seen: %s)" % (key, self.diagnostics and self.diagnostics.get(key)))

    def test_live_parameters(self):
        # The server starts from the node's loaded parameters, not from the cfg's defaults (steps 1, tolerance 0.002).
        config = self.client.get_configuration(timeout=WAIT)
        self.assertEqual(config["steps_per_waypoint"], 1)
        self.assertAlmostEqual(config["tolerance"], 0.0005)
        self.assertAlmostEqual(rospy.get_param(NODE + "/tolerance"), 0.0005)
        self.diagnostic("last_reconfigure", lambda v: v == "none")

        self.assertEqual(self.reach(GOALS[0]).steps, 1)

        config = self.client.update_configuration({"steps_per_waypoint": 3})
        self.assertEqual(config["steps_per_waypoint"], 3)
        self.assertEqual(rospy.get_param(NODE + "/steps_per_waypoint"), 3)
        self.diagnostic("last_reconfigure", lambda v: v == "steps_per_waypoint 1 -> 3")
        self.diagnostic("steps_per_waypoint", lambda v: v == "3")
        result = self.reach(GOALS[1])
        self.assertGreater(result.steps, 1, "the limb differs from the IK model: corrections follow")
        self.assertLessEqual(result.steps, 3)

        # Above max_tension (10 N), within the cfg's range: refused by the node, the previous value kept and logged.
        config = self.client.update_configuration({"pretension": 20.0, "redundancy": "pretension"})
        self.assertEqual(config["pretension"], 0.0)
        self.assertEqual(config["redundancy"], "min_tension")
        self.assertEqual(rospy.get_param(NODE + "/pretension"), 0.0)
        self.diagnostic("last_reconfigure", lambda v: v.startswith("refused: ") and "pretension" in v)
        self.diagnostic("refine", lambda v: v == "min_tension")
        self.wait_for(lambda: any(m.level == Log.WARN and "live parameters refused" in m.msg and "pretension" in m.msg
                                  for m in self.logs), "the WARN of the refusal")
        result = self.reach(GOALS[2])
        self.assertGreater(result.steps, 1)
        self.assertLessEqual(result.steps, 3)
        self.assertTrue(result.refined)

        # Refinement off while the node runs: the next goal's result says so.
        config = self.client.update_configuration({"refine": False, "feedback_gain": 0.5})
        self.assertFalse(config["refine"])
        self.assertAlmostEqual(rospy.get_param(NODE + "/feedback/gain"), 0.5)
        self.diagnostic("refine", lambda v: v == "off")
        self.diagnostic("feedback_gain", lambda v: abs(float(v or "nan") - 0.5) < 1e-9)
        self.assertFalse(self.reach(GOALS[3]).refined)
        config = self.client.update_configuration({"refine": True, "steps_per_waypoint": 1})
        result = self.reach(GOALS[4])
        self.assertTrue(result.refined)
        self.assertEqual(result.steps, 1)


if __name__ == "__main__":
    rospy.init_node("test_live_parameters")
    rostest.rosrun("kt_inverse", "inverse_node_live_parameters", LiveParameters)
