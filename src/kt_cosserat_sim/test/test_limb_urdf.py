#!/usr/bin/env python3
"""scripts/limb_urdf.py, the URDF of one limb of several (limb_sim.launch's limb_name:= and base_xyz:=): the shipped
URDF unchanged without a prefix or offset; with them every link but the shared root named PREFIX/link, the joints'
links renamed alike, the joint names kept, the mount moved by the offset; bad input refused with exit status 1 and
a message, nothing read from a FIFO. Offline: no ROS graph."""
import os
import subprocess
import sys
import tempfile
import unittest
import xml.etree.ElementTree as ET

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.join(HERE, '..', 'scripts', 'limb_urdf.py')
URDF = os.path.join(HERE, '..', 'urdf', 'limb.urdf')


def run(*args, timeout=30):
    return subprocess.run([sys.executable, SCRIPT] + list(args), capture_output=True, text=True, timeout=timeout)


class LimbUrdf(unittest.TestCase):
    def test_no_prefix_and_no_offset_leave_the_file_as_it_is(self):
        out = run(URDF)
        self.assertEqual(out.returncode, 0, out.stderr)
        with open(URDF, encoding='utf-8') as f:
            self.assertEqual(out.stdout, f.read())

    def test_prefix_names_every_link_but_the_root_and_offset_moves_the_mount(self):
        out = run(URDF, '--prefix', 'left', '--offset', '0 0.4 -0.25')
        self.assertEqual(out.returncode, 0, out.stderr)
        robot = ET.fromstring(out.stdout)
        original = ET.parse(URDF).getroot()
        links = [link.get('name') for link in robot.findall('link')]
        expected = [n if n == 'world' else 'left/' + n for n in (link.get('name') for link in original.findall('link'))]
        self.assertEqual(links, expected)
        self.assertIn('left/limb_base', links)
        self.assertIn('left/limb_tip', links)
        self.assertEqual([j.get('name') for j in robot.findall('joint')],
                         [j.get('name') for j in original.findall('joint')])
        for joint, before in zip(robot.findall('joint'), original.findall('joint')):
            for end in ('parent', 'child'):
                name = before.find(end).get('link')
                self.assertEqual(joint.find(end).get('link'), name if name == 'world' else 'left/' + name)
            xyz = [float(v) for v in joint.find('origin').get('xyz').split()]
            xyz_before = [float(v) for v in before.find('origin').get('xyz').split()]
            shift = [0.0, 0.4, -0.25] if before.find('parent').get('link') == 'world' else [0.0, 0.0, 0.0]
            for a, b, d in zip(xyz, xyz_before, shift):
                self.assertAlmostEqual(a, b + d, delta=1e-12, msg=joint.get('name'))
            self.assertEqual(joint.find('origin').get('rpy'), before.find('origin').get('rpy'))

    def test_nested_prefix(self):
        out = run(URDF, '--prefix', 'cell_2/left')
        self.assertEqual(out.returncode, 0, out.stderr)
        self.assertIn('cell_2/left/limb_tip', [link.get('name') for link in ET.fromstring(out.stdout).findall('link')])

    def test_bad_input_is_refused_with_a_reason(self):
        with tempfile.TemporaryDirectory() as tmp:
            def write(name, text):
                path = os.path.join(tmp, name)
                with open(path, 'w', encoding='utf-8') as f:
                    f.write(text)
                return path
            def write_bytes(name, data):
                path = os.path.join(tmp, name)
                with open(path, 'wb') as f:
                    f.write(data)
                return path
            fifo = os.path.join(tmp, 'fifo')
            os.mkfifo(fifo)
            cases = [
                ((URDF, '--prefix', '/left'), 'prefix'),
                ((URDF, '--prefix', 'left/'), 'prefix'),
                ((URDF, '--prefix', 'a b'), 'prefix'),
                ((URDF, '--prefix', 'le"ft'), 'prefix'),
                ((URDF, '--offset', '0 nan 0'), 'offset'),
                ((URDF, '--offset', '0 1e300 0'), 'offset'),
                ((URDF, '--offset', '1 2'), 'offset'),
                ((URDF, '--offset', 'x y z'), 'offset'),
                ((os.path.join(tmp, 'missing.urdf'), '--prefix', 'a'), 'cannot read'),
                ((fifo, '--prefix', 'a'), 'not a regular file'),
                ((tmp, '--prefix', 'a'), 'not a regular file'),
                ((write('broken.urdf', '<robot><link'), '--prefix', 'a'), 'not a readable URDF'),
                ((write('html.urdf', '<html/>'), '--prefix', 'a'), 'not a URDF'),
                ((write('two_roots.urdf', '<robot><link name="a"/><link name="b"/></robot>'), '--prefix', 'a'),
                 '2 root links'),
                ((write('no_child.urdf', '<robot><link name="a"/><joint name="j"><parent link="a"/></joint></robot>'),
                  '--prefix', 'p'), 'no child link'),
                ((write('bad_origin.urdf', '<robot><link name="w"/><link name="b"/><joint name="j" type="fixed">'
                        '<parent link="w"/><child link="b"/><origin xyz="1 2"/></joint></robot>'),
                  '--offset', '1 0 0'), 'origin xyz'),
                ((write_bytes('binary.urdf', b'\xff\xfe\x00<robot/>'), '--prefix', 'a'), 'cannot read'),
            ]
            for args, reason in cases:
                out = run(*args)
                self.assertEqual(out.returncode, 1, '%s: %s' % (args, out.stdout))
                self.assertIn(reason, out.stderr, args)
                self.assertEqual(out.stdout, '', args)
            # After the refusals, a good input still gets its answer.
            self.assertEqual(run(URDF, '--prefix', 'right').returncode, 0)


if __name__ == '__main__':
    import rosunit
    rosunit.unitrun('kt_cosserat_sim', 'test_limb_urdf', LimbUrdf)
