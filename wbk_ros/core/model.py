# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The robot model: a URDF loaded into Pinocchio with a free-flyer root or a fixed base."""

from dataclasses import dataclass
import enum
import os
from pathlib import Path
import xml.etree.ElementTree as ElementTree

import pinocchio as pin

from wbk_ros.core.errors import FrameError, ModelError

MAX_DESCRIPTION_BYTES = 10 * 1024 * 1024
"""Largest robot description accepted; real URDFs are well under 1 MiB."""

LATE_PREFIX = '~'
"""Sorts after every name character, so renamed joints are built after their siblings."""


class JointKind(enum.Enum):
    """How a movable joint's JointState position enters q."""

    SCALAR = 1
    """Revolute or prismatic: q holds the position itself."""
    UNBOUNDED = 2
    """Continuous: q holds (cos, sin) of the position."""


@dataclass(frozen=True)
class JointSlot:
    """Where a movable joint lives in q (`idx_q`) and v (`idx_v`)."""

    name: str
    kind: JointKind
    idx_q: int
    idx_v: int


class RobotModel:
    """A Pinocchio model of one URDF, with the names ROS messages use."""

    def __init__(self, pin_model: pin.Model, floating_base: bool):
        self.pin_model = pin_model
        self.floating_base = floating_base
        self.name: str = pin_model.name
        frames = pin_model.frames
        self.link_names: tuple = tuple(f.name for f in frames if f.type == pin.FrameType.BODY)
        """URDF links (Pinocchio BODY frames) in model order."""
        self.root_link: str = self.link_names[0]
        self.joint_slots: dict = {}
        """Independent movable joints by name, in model order."""
        self.mimic_joint_names: tuple = ()
        self._classify_joints()
        self.joint_names: tuple = tuple(self.joint_slots)
        """Movable joints that JointState must provide (mimic joints excluded), model order."""

    @classmethod
    def from_xml(cls, xml: str, floating_base: bool = True) -> 'RobotModel':
        """Build the model of a URDF given as an XML string."""
        root = _parse_description(xml)
        late = _joints_to_visit_late(root)
        if late:
            xml = _rename_joints(root, {name: LATE_PREFIX + name for name in late})
        try:
            if floating_base:
                pin_model = pin.buildModelFromXML(xml, pin.JointModelFreeFlyer(), mimic=True)
            else:
                pin_model = pin.buildModelFromXML(xml, mimic=True)
        except (ValueError, RuntimeError) as error:
            raise ModelError(f'Pinocchio cannot build the model: {error}') from None
        _restore_joint_names(pin_model, late)
        return cls(pin_model, floating_base)

    @classmethod
    def from_file(cls, path: 'str | os.PathLike', floating_base: bool = True) -> 'RobotModel':
        """Build the model of a URDF file."""
        path = Path(path)
        if not path.is_file():
            raise ModelError(f'URDF file not found: {path}')
        if path.stat().st_size > MAX_DESCRIPTION_BYTES:
            raise ModelError(f'URDF file {path} is over the {MAX_DESCRIPTION_BYTES} byte limit')
        return cls.from_xml(path.read_text(encoding='utf-8'), floating_base)

    @property
    def nq(self) -> int:
        """Size of the configuration q."""
        return self.pin_model.nq

    @property
    def nv(self) -> int:
        """Size of the generalized velocity v (6 + n with a floating base)."""
        return self.pin_model.nv

    @property
    def root_joint_id(self) -> int:
        """Pinocchio joint the root link moves with (the free flyer, or the universe)."""
        return 1 if self.floating_base else 0

    def frame_id(self, name: str) -> int:
        """Pinocchio frame index of a link or other URDF frame."""
        if not isinstance(name, str) or not self.pin_model.existFrame(name):
            raise FrameError(f'Frame "{name}" not found in robot model "{self.name}"')
        return self.pin_model.getFrameId(name)

    def root_from_frame(self, name: str) -> pin.SE3:
        """Placement `root_M_frame` of a frame rigidly attached to the root link."""
        frame = self.pin_model.frames[self.frame_id(name)]
        if frame.parentJoint != self.root_joint_id:
            mover = self.pin_model.names[frame.parentJoint]
            raise FrameError(
                f'Frame "{name}" is moved by joint "{mover}"; '
                f'the base frame must be fixed to the root link "{self.root_link}"')
        return frame.placement

    def _classify_joints(self) -> None:
        mimic = []
        for joint_id in range(self.root_joint_id + 1, self.pin_model.njoints):
            joint = self.pin_model.joints[joint_id]
            name = self.pin_model.names[joint_id]
            if joint.shortname() == 'JointModelMimic':
                mimic.append(name)
            elif joint.nq == 1 and joint.nv == 1:
                self.joint_slots[name] = JointSlot(
                    name, JointKind.SCALAR, joint.idx_q, joint.idx_v)
            elif joint.nq == 2 and joint.nv == 1:
                self.joint_slots[name] = JointSlot(
                    name, JointKind.UNBOUNDED, joint.idx_q, joint.idx_v)
            else:
                raise ModelError(
                    f'joint "{name}" ({joint.shortname()}) has {joint.nv} degrees of freedom; '
                    'sensor_msgs/JointState can only drive 1-DoF joints')
        self.mimic_joint_names = tuple(mimic)


def _parse_description(xml: str) -> ElementTree.Element:
    """Parse a URDF, refusing one that is empty, oversized, entity-laden or without links."""
    if not isinstance(xml, str) or not xml.strip():
        raise ModelError('robot description is empty')
    size = len(xml.encode('utf-8', errors='replace'))
    if size > MAX_DESCRIPTION_BYTES:
        raise ModelError(
            f'robot description is {size} bytes, over the {MAX_DESCRIPTION_BYTES} byte limit')
    if '<!DOCTYPE' in xml or '<!ENTITY' in xml:
        raise ModelError('robot description declares a DOCTYPE or XML entities; URDF needs none')
    try:
        root = ElementTree.fromstring(xml)
    except ElementTree.ParseError as error:
        raise ModelError(f'robot description is not well-formed XML: {error}') from None
    if root.tag != 'robot':
        raise ModelError(f'robot description has root element <{root.tag}>, not <robot>')
    if root.find('link') is None:
        raise ModelError(f'robot description "{root.get("name", "")}" has no <link>')
    return root


def _joints_to_visit_late(root: ElementTree.Element) -> set:
    """
    Joints whose subtree holds a mimic joint whose leader lies outside that subtree.

    Pinocchio needs each mimic leader built before its follower, and builds sibling joints in
    name order; renaming these joints to sort last puts every leader first.
    """
    leader_of, children = {}, {}
    for joint in root.findall('joint'):
        parent, child, mimic = joint.find('parent'), joint.find('child'), joint.find('mimic')
        if parent is None or child is None:
            continue
        children.setdefault(parent.get('link'), []).append((joint.get('name'), child.get('link')))
        if mimic is not None:
            leader_of[joint.get('name')] = mimic.get('joint')
    if not leader_of:
        return set()
    late = set()
    for joint, link in (pair for pairs in children.values() for pair in pairs):
        subtree = _subtree_joints(joint, link, children)
        if any(follower in subtree and leader not in subtree
               for follower, leader in leader_of.items()):
            late.add(joint)
    return late


def _subtree_joints(joint: str, link: str, children: dict) -> set:
    found, stack = {joint}, [link]
    while stack:
        for name, child in children.get(stack.pop(), ()):
            if name not in found:
                found.add(name)
                stack.append(child)
    return found


def _rename_joints(root: ElementTree.Element, names: dict) -> str:
    for joint in root.findall('joint'):
        joint.set('name', names.get(joint.get('name'), joint.get('name')))
        mimic = joint.find('mimic')
        if mimic is not None:
            mimic.set('joint', names.get(mimic.get('joint'), mimic.get('joint')))
    return ElementTree.tostring(root, encoding='unicode')


def _restore_joint_names(pin_model: pin.Model, renamed: set) -> None:
    for joint_id, name in enumerate(pin_model.names):
        if name.startswith(LATE_PREFIX) and name[len(LATE_PREFIX):] in renamed:
            pin_model.names[joint_id] = name[len(LATE_PREFIX):]
    for frame in pin_model.frames:
        if frame.name.startswith(LATE_PREFIX) and frame.name[len(LATE_PREFIX):] in renamed:
            frame.name = frame.name[len(LATE_PREFIX):]
