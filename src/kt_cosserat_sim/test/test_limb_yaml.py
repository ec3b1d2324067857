#!/usr/bin/env python3
"""config/limb.yaml (the limb file: model and solver) and config/limb_sim.yaml (limb_sim_node's own parameters)
together name every parameter of limb_sim_node, each in one of them, with exactly the value the library uses by
default (which `limb_sim_node --print-defaults` prints), so that the shipped configs and the library cannot drift
apart; the limb file holds the limb's keys only (those of the library's limb file, the first block that
--print-defaults prints, up to publish_rate). Offline: no ROS graph."""
import os
import subprocess
import sys
import unittest

import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
LIMB_YAML = os.path.join(HERE, '..', 'config', 'limb.yaml')
LIMB_SIM_YAML = os.path.join(HERE, '..', 'config', 'limb_sim.yaml')


def find_limb_sim_node():
    if os.environ.get('KT_LIMB_SIM_NODE'):
        return os.environ['KT_LIMB_SIM_NODE']
    from catkin.find_in_workspaces import find_in_workspaces
    found = find_in_workspaces(['libexec'], project='kt_cosserat_sim', path='limb_sim_node', first_match_only=True)
    return found[0] if found else None


def flatten(tree, prefix=''):
    flat = {}
    for key, value in tree.items():
        if isinstance(value, dict):
            flat.update(flatten(value, prefix + key + '/'))
        else:
            flat[prefix + key] = value
    return flat


class LimbYaml(unittest.TestCase):
    def setUp(self):
        node = find_limb_sim_node()
        self.assertTrue(node and os.access(node, os.X_OK),
                        'limb_sim_node (kt_cosserat_sim) is not built; build the workspace first')
        printed = subprocess.run([node, '--print-defaults'], check=True, capture_output=True, text=True).stdout
        self.defaults = flatten(yaml.safe_load(printed))
        # --print-defaults writes the limb file's layout first (toLimbYaml), then the node's keys from publish_rate.
        self.limb_keys = set(flatten(yaml.safe_load(printed[:printed.index('publish_rate:')])))
        with open(LIMB_YAML) as f:
            self.limb = flatten(yaml.safe_load(f))
        with open(LIMB_SIM_YAML) as f:
            self.node = flatten(yaml.safe_load(f))
        self.config = dict(self.limb)
        self.config.update(self.node)

    def test_names_every_parameter(self):
        self.assertEqual(sorted(self.config), sorted(self.defaults))

    def test_the_limb_file_holds_the_limb_and_limb_sim_yaml_the_rest(self):
        self.assertEqual(sorted(self.limb), sorted(self.limb_keys))
        self.assertEqual(sorted(self.node), sorted(set(self.defaults) - self.limb_keys))

    def test_values_are_the_library_defaults(self):
        for key, default in sorted(self.defaults.items()):
            self.assertIn(key, self.config)
            value = self.config[key]
            # Same YAML type: a float written as "70e3" would be a string, "20" an int where a float is meant.
            self.assertIs(type(value), type(default), '%s: %r is a %s, the default %r a %s'
                          % (key, value, type(value).__name__, default, type(default).__name__))
            if isinstance(default, list):
                self.assertEqual(len(value), len(default), key)
                for v, d in zip(value, default):
                    self.assertAlmostEqual(v, d, delta=1e-12 * max(1.0, abs(d)), msg=key)
            elif isinstance(default, float):
                self.assertAlmostEqual(value, default, delta=1e-12 * max(1.0, abs(default)), msg=key)
            else:
                self.assertEqual(value, default, key)


if __name__ == '__main__':
    import rosunit
    rosunit.unitrun('kt_cosserat_sim', 'test_limb_yaml', LimbYaml)
