#!/usr/bin/python3
"""models/maneuvers_mu02.csv is what its recipe (models/README.md, "The maneuver experience") makes with today's
planner: the recipe's first goals (its walk's first 60 tips) give the file's first rows, bit for bit. The planner
answers goal k from the goals before it alone, and the memory only grows while it holds fewer than 4096, so a planner
change that changes answers shows here, and the file must then be made again by the recipe."""
import os
import subprocess
import sys
import tempfile
import unittest

from built_tools import find_tool

HERE = os.path.dirname(os.path.abspath(__file__))
SHIPPED = os.path.join(HERE, '..', 'models', 'maneuvers_mu02.csv')
HISTORIES = os.path.join(HERE, '..', 'scripts', 'kt_tension_histories')
GOALS = 60


class ShippedExperience(unittest.TestCase):

    def test_the_recipes_first_goals_give_the_files_first_rows(self):
        tensions = subprocess.run([sys.executable, HISTORIES, '--kind', 'walk', '--count', str(GOALS), '--seed',
                                   '4000'], capture_output=True, text=True, check=True).stdout
        goals = subprocess.run([find_tool('kt_cosserat_sim', 'kt_forward'), '--tendon-friction', '0.2'], input=tensions,
                               capture_output=True, text=True, check=True).stdout
        self.assertEqual(len(goals.splitlines()), GOALS)
        with tempfile.TemporaryDirectory() as tmp:
            made = os.path.join(tmp, 'maneuvers.csv')
            ik = subprocess.run([find_tool('kt_inverse', 'kt_ik'), '--tendon-friction', '0.2', '--no-experience',
                                 '--save-experience', made], input=goals, capture_output=True, text=True, timeout=120)
            self.assertEqual(ik.returncode, 0, ik.stderr)
            with open(made) as f:
                lines = f.read().splitlines()
        with open(SHIPPED) as f:
            shipped = f.read().splitlines()
        rows = [line for line in lines if not line.startswith('#')][1:]
        self.assertGreater(len(rows), GOALS / 2, 'most walk goals are answered by maneuvers')
        self.assertEqual(lines, shipped[:len(lines)],
                         'the planner answers differently: make models/maneuvers_mu02.csv again (models/README.md)')


if __name__ == '__main__':
    import rosunit
    rosunit.unitrun('kt_inverse', 'test_shipped_experience', ShippedExperience)
