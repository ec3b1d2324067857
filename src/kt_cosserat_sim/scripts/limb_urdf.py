#!/usr/bin/env python3
"""Prints a limb's URDF as one limb of several sees it: every link but the root (the world the limbs share) named
PREFIX/link, so that its tf frames are apart from the other limbs' and rviz's RobotModel finds them without a TF
prefix, and the mount moved by OFFSET metres in the root frame (the joints that hang on the root). Joint names
stay (each limb's joints live in its own namespace). With no prefix and a zero offset the file's text comes out
unchanged. launch/limb_sim.launch loads robot_description through it (limb_name:=, base_xyz:=).

Usage: limb_urdf.py URDF [--prefix NAME] [--offset "X Y Z"]
Exit status 1 with a message on stderr for an unreadable or malformed URDF, a bad prefix or a bad offset."""
import argparse
import math
import os
import re
import stat
import sys
import xml.etree.ElementTree as ET

# A tf2 frame's segments: no leading '/' (tf2 refuses it), no empty segment, no characters a shell or XML mangles.
PREFIX = re.compile(r'^[A-Za-z_][A-Za-z0-9_]*(/[A-Za-z_][A-Za-z0-9_]*)*$')
MAX_OFFSET = 1000.0  # m: a limb placed farther than this from the shared world is a typo, not a cell layout


class UrdfError(Exception):
    pass


def parse_offset(text):
    parts = text.replace(',', ' ').split()
    try:
        values = [float(p) for p in parts]
    except ValueError:
        raise UrdfError('offset %r: three numbers (m) expected, e.g. "0 0.5 0"' % text)
    if len(values) != 3 or not all(math.isfinite(v) and abs(v) <= MAX_OFFSET for v in values):
        raise UrdfError('offset %r: three finite numbers (m) of at most %g expected' % (text, MAX_OFFSET))
    return values


def root_link(robot):
    links = [link.get('name') for link in robot.findall('link')]
    children = {child.get('link') for child in robot.findall('joint/child')}
    roots = [name for name in links if name not in children]
    if len(roots) != 1:
        raise UrdfError('the URDF has %d root links (%s); one is expected' % (len(roots), ', '.join(map(str, roots))))
    return roots[0]


def moved_origin(joint, offset):
    origin = joint.find('origin')
    if origin is None:
        origin = ET.SubElement(joint, 'origin')
    try:
        xyz = [float(v) for v in origin.get('xyz', '0 0 0').split()]
    except ValueError:
        xyz = []
    if len(xyz) != 3:
        raise UrdfError('joint %r: origin xyz %r is not three numbers' % (joint.get('name'), origin.get('xyz')))
    # The offset is a translation in the root frame, applied before the joint's own origin (T = Trans(b) Trans(xyz)
    # Rot(rpy)): adding it to xyz is exact whatever the rotation.
    origin.set('xyz', ' '.join(repr(a + b) for a, b in zip(xyz, offset)))


def limb_urdf(text, prefix, offset):
    if prefix and not PREFIX.match(prefix):
        raise UrdfError('prefix %r: letters, digits and _ in segments separated by /, not starting with /' % prefix)
    if not prefix and not any(offset):
        return text
    try:
        robot = ET.fromstring(text)
    except ET.ParseError as e:
        raise UrdfError('not a readable URDF: %s' % e)
    if robot.tag != 'robot':
        raise UrdfError('not a URDF: the root element is <%s>, not <robot>' % robot.tag)
    root = root_link(robot)
    renamed = (lambda name: name if name == root else prefix + '/' + name) if prefix else (lambda name: name)
    for link in robot.findall('link'):
        link.set('name', renamed(link.get('name')))
    for joint in robot.findall('joint'):
        for end in ('parent', 'child'):
            element = joint.find(end)
            if element is None or element.get('link') is None:
                raise UrdfError('joint %r has no %s link' % (joint.get('name'), end))
            element.set('link', renamed(element.get('link')))
        if joint.find('parent').get('link') == root and any(offset):
            moved_origin(joint, offset)
    return '<?xml version="1.0"?>\n' + ET.tostring(robot, encoding='unicode') + '\n'


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('urdf')
    parser.add_argument('--prefix', default='', help='the limb\'s name: its frames become NAME/link')
    parser.add_argument('--offset', default='0 0 0', help='m, "X Y Z": the mount moved in the root frame')
    args = parser.parse_args(argv)
    try:
        offset = parse_offset(args.offset)
        try:
            # A FIFO or a device would block or never end: only a regular file is read.
            if not stat.S_ISREG(os.stat(args.urdf).st_mode):
                raise UrdfError('not a regular file')
            with open(args.urdf, encoding='utf-8') as f:
                text = f.read(16 * 1024 * 1024 + 1)
        except (OSError, UnicodeDecodeError) as e:
            raise UrdfError('cannot read it: %s' % e)
        if len(text) > 16 * 1024 * 1024:
            raise UrdfError('larger than 16 MiB: not a limb description')
        sys.stdout.write(limb_urdf(text, args.prefix.strip(), offset))
    except UrdfError as e:
        print('limb_urdf.py: %s: %s' % (args.urdf, e), file=sys.stderr)
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
