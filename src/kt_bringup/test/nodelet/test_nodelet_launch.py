#!/usr/bin/env python3
"""launch/bringup_nodelet.launch is launch/bringup.launch with nodelets: the same arguments (names, defaults, docs),
kt_inverse_node's parameters as kt_inverse's inverse_node.launch sets them for bringup.launch, limb_sim_node's and
robot_description as kt_cosserat_sim's limb_sim.launch sets them for bringup.launch (its limb and config are
bringup.launch's sim_limb and sim_config), and both nodelets in the one manager, required and respawned as
bringup.launch's nodes. Offline: the launch files' XML only."""
import os
import re
import sys
import unittest
import xml.etree.ElementTree as ET

import rospkg

LAUNCH = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', 'launch')


def parse(name, package=None):
    """A launch file of this package, or of `package` where $(find package) has it."""
    folder = os.path.join(rospkg.RosPack().get_path(package), 'launch') if package else LAUNCH
    return ET.parse(os.path.join(folder, name)).getroot()


def user_args(root):
    """The arguments a caller can set (default=, not value=): name -> (default, doc)."""
    return {a.get('name'): (a.get('default'), a.get('doc')) for a in root.findall('arg') if a.get('value') is None}


def node(root, name):
    found = [n for n in root.iter('node') if n.get('name') == name]
    assert len(found) == 1, name
    return found[0]


def children(element, renames=None):
    text = [ET.tostring(child, encoding='unicode').strip() for child in element if child.tag is not ET.Comment]
    for old, new in (renames or {}).items():
        text = [t.replace('$(arg %s)' % old, '$(arg %s)' % new) for t in text]
    return text


class NodeletLaunchMatchesBringup(unittest.TestCase):

    def setUp(self):
        self.bringup = parse('bringup.launch')
        self.limb_sim = parse('limb_sim.launch', 'kt_cosserat_sim')
        self.inverse_node = parse('inverse_node.launch', 'kt_inverse')
        self.nodelet = parse('bringup_nodelet.launch')

    def test_same_arguments(self):
        self.assertEqual(user_args(self.nodelet), user_args(self.bringup))

    def test_inverse_node_parameters_are_bringups(self):
        self.assertEqual(children(node(self.nodelet, 'kt_inverse_node')),
                         children(node(self.inverse_node, 'kt_inverse_node')))

    def test_limb_parameters_are_limb_sims(self):
        # bringup.launch passes sim_limb as limb_sim.launch's limb, sim_config as its config
        renames = {'limb': 'sim_limb', 'config': 'sim_config'}
        self.assertEqual(children(node(self.nodelet, 'limb_sim_node')),
                         children(node(self.limb_sim, 'limb_sim_node'), renames))
        description = lambda root: [ET.tostring(p, encoding='unicode').strip() for p in root.findall('param')
                                    if p.get('name') == 'robot_description']
        self.assertEqual(description(self.nodelet), description(self.limb_sim))

    def test_both_nodelets_in_one_manager(self):
        manager = node(self.nodelet, 'kt_nodelet_manager')
        self.assertEqual((manager.get('pkg'), manager.get('type'), manager.get('args')), ('nodelet', 'nodelet', 'manager'))
        loads = {'limb_sim_node': 'kt_cosserat_sim/LimbSimNodelet', 'kt_inverse_node': 'kt_inverse/InverseNodelet'}
        for name, plugin in loads.items():
            loader = node(self.nodelet, name)
            self.assertEqual(loader.get('args'), 'load %s kt_nodelet_manager' % plugin)
        for name in ['kt_nodelet_manager'] + list(loads):
            n = node(self.nodelet, name)
            self.assertEqual((n.get('required'), n.get('respawn')), ('$(arg required)', '$(arg respawn)'), name)


if __name__ == '__main__':
    import rosunit
    rosunit.unitrun('kt_bringup', 'test_nodelet_launch', NodeletLaunchMatchesBringup)
