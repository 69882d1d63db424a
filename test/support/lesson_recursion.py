# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
The lesson's recursion, written from the URDF alone: an independent reference for the core.

Parent map from the XML, per-joint exponential (Rodrigues), world transforms composed root to
leaf, Jacobian columns for ancestor joints only, and a base block that is the motion transform
of the base, not the identity. Mimic joints add their multiplier times their column to the leader.
"""
import xml.etree.ElementTree as ElementTree

import numpy as np


def skew(w):
    return np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])


def rodrigues(axis, angle):
    k = skew(axis / np.linalg.norm(axis))
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


def rpy_matrix(r, p, y):
    return (rodrigues(np.array([0, 0, 1.0]), y) @ rodrigues(np.array([0, 1.0, 0]), p)
            @ rodrigues(np.array([1.0, 0, 0]), r))


def floats(text, default):
    return np.array([float(x) for x in text.split()]) if text else np.array(default, float)


class Tree:
    """Parent map and joint data read straight from the URDF."""

    def __init__(self, xml):
        root = ElementTree.fromstring(xml)
        self.joints = {}
        for joint in root.findall('joint'):
            origin = joint.find('origin')
            axis = joint.find('axis')
            mimic = joint.find('mimic')
            self.joints[joint.find('child').get('link')] = {
                'name': joint.get('name'),
                'type': joint.get('type'),
                'parent': joint.find('parent').get('link'),
                'xyz': floats(origin.get('xyz') if origin is not None else '', [0, 0, 0]),
                'rpy': floats(origin.get('rpy') if origin is not None else '', [0, 0, 0]),
                'axis': floats(axis.get('xyz') if axis is not None else '', [1, 0, 0]),
                'mimic': None if mimic is None else (
                    mimic.get('joint'), float(mimic.get('multiplier', 1)),
                    float(mimic.get('offset', 0))),
            }
        children = set(self.joints)
        self.root = next(link.get('name') for link in root.findall('link')
                         if link.get('name') not in children)

    def path(self, link):
        """Links from the root to `link` (the unique path of the tree)."""
        chain = [link]
        while chain[-1] != self.root:
            chain.append(self.joints[chain[-1]]['parent'])
        return chain[::-1]

    def world(self, base_rotation, base_position, angles):
        """World rotation and position of every link, and of every joint's frame."""
        pose = {self.root: (base_rotation, base_position)}
        todo = list(self.joints)
        while todo:
            link = todo.pop(0)
            joint = self.joints[link]
            if joint['parent'] not in pose:
                todo.append(link)
                continue
            r_p, p_p = pose[joint['parent']]
            r_j = r_p @ rpy_matrix(*joint['rpy'])
            p_j = p_p + r_p @ joint['xyz']
            value = self.angle(joint, angles)
            if joint['type'] in ('revolute', 'continuous'):
                pose[link] = (r_j @ rodrigues(joint['axis'], value), p_j)
            elif joint['type'] == 'prismatic':
                pose[link] = (r_j, p_j + r_j @ (joint['axis'] * value))
            else:
                pose[link] = (r_j, p_j)
        return pose

    def angle(self, joint, angles):
        if joint['mimic']:
            leader, multiplier, offset = joint['mimic']
            return multiplier * angles[leader] + offset
        return angles.get(joint['name'], 0.0)

    def jacobian(self, link, pose, base_rotation, base_position, column_of, nv):
        """LOCAL_WORLD_ALIGNED Jacobian of `link`: base block and ancestor-joint columns."""
        jacobian = np.zeros((6, nv))
        p_i = pose[link][1]
        for k in range(3):
            axis = base_rotation[:, k]
            jacobian[:3, k] = axis
            jacobian[:3, 3 + k] = np.cross(axis, p_i - base_position)
            jacobian[3:, 3 + k] = axis
        for child in self.path(link)[1:]:
            joint = self.joints[child]
            if joint['type'] == 'fixed':
                continue
            leader, multiplier = joint['name'], 1.0
            if joint['mimic']:
                leader, multiplier = joint['mimic'][0], joint['mimic'][1]
            r_c, p_c = pose[child]
            axis = r_c @ (joint['axis'] / np.linalg.norm(joint['axis']))
            if joint['type'] == 'prismatic':
                column = np.concatenate([axis, np.zeros(3)])
            else:
                column = np.concatenate([np.cross(axis, p_i - p_c), axis])
            jacobian[:, column_of[leader]] += multiplier * column
        return jacobian
