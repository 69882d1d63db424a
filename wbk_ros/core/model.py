# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The robot model: a URDF loaded into Pinocchio with a free-flyer root or a fixed base."""

import contextlib
from dataclasses import dataclass
import enum
import os
import tempfile
from typing import Optional, Sequence
from xml.etree import ElementTree

import numpy as np
import pinocchio as pin

from wbk_ros.core.description import (
    MAX_DESCRIPTION_BYTES,
    parse_description,
    read_description_file,
    UrdfDescription,
)
from wbk_ros.core.errors import FrameError, ModelError
from wbk_ros.core.frame_names import FrameResolver
from wbk_ros.core.mimic import MimicCoupling

__all__ = ['JointKind', 'JointSlot', 'MAX_DESCRIPTION_BYTES', 'RobotModel']

LATE_PREFIX = '~'
"""Sorts after every name character, so renamed joints are built after their siblings."""
ONE_DOF_TYPES = ('revolute', 'continuous', 'prismatic')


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
    """
    A Pinocchio model of one URDF, with the names ROS messages use.

    q and v are the independent coordinates: `nq` and `nv` (6 + n with a floating base) leave
    out every mimic joint. Where Pinocchio's native mimic builds the model they are Pinocchio's
    own; otherwise `coupling` maps them onto the followers Pinocchio runs as ordinary joints.
    """

    def __init__(self, pin_model: pin.Model, floating_base: bool,
                 coupling: Optional[MimicCoupling] = None, joint_types: Optional[dict] = None,
                 urdf_joints: tuple = ()):
        self.pin_model = pin_model
        self.floating_base = floating_base
        self.coupling = coupling
        """None on the native path (Pinocchio drives the mimic joints itself)."""
        self.name: str = pin_model.name
        self._frames = FrameResolver(pin_model, self.name)
        frames = pin_model.frames
        self.link_names: tuple = tuple(f.name for f in frames if f.type == pin.FrameType.BODY)
        """URDF links (Pinocchio BODY frames) in model order."""
        self.root_link: str = self.link_names[0]
        self.joint_slots: dict = {}
        """Independent movable joints by name, in model order."""
        self.mimic_joint_names: tuple = ()
        self._classify_joints(joint_types or {})
        self.joint_names: tuple = tuple(self.joint_slots)
        """Movable joints that JointState must provide (mimic joints excluded), model order."""
        self.urdf_joints: tuple = urdf_joints
        """(joint, type, parent link, child link) of every URDF joint, in file order."""
        self.mass: float = pin.computeTotalMass(pin_model)
        """Total mass [kg] from the URDF's <inertial> tags; 0 where it has none (no CoM)."""

    @classmethod
    def from_xml(cls, xml: str, floating_base: bool = True) -> 'RobotModel':
        """Build the model of a URDF given as an XML string."""
        description = parse_description(xml)
        late = _joints_to_visit_late(description)
        if late:
            xml = _rename_joints(description.root, {name: LATE_PREFIX + name for name in late})
        coupling = None
        try:
            pin_model = _build(xml, floating_base, mimic=bool(description.mimics))
        except ModelError:
            if not description.mimics:
                raise
            pin_model = _build(xml, floating_base, mimic=False)
            _restore_joint_names(pin_model, late)
            coupling = MimicCoupling(pin_model, description.mimics)
        else:
            _restore_joint_names(pin_model, late)
        urdf_joints = tuple((joint.get('name'), joint.get('type', ''),
                             joint.find('parent').get('link'), joint.find('child').get('link'))
                            for joint in description.root.findall('joint')
                            if joint.find('parent') is not None
                            and joint.find('child') is not None)
        return cls(pin_model, floating_base, coupling, description.joint_types, urdf_joints)

    @classmethod
    def from_file(cls, path: 'str | os.PathLike', floating_base: bool = True) -> 'RobotModel':
        """Build the model of a URDF file (decoded as its XML declaration says)."""
        return cls.from_xml(read_description_file(path), floating_base)

    def joints_moving(self, frame_names: Sequence[str]) -> tuple:
        """
        Return the movable joints whose motion moves any of these frames: their chains.

        Read off the frames' Jacobians at a generic configuration: a joint that is no ancestor of
        a frame has an exactly zero column; an ancestor's column is never zero (its axis).
        """
        data = self.pin_model.createData()
        rng = np.random.default_rng(0)
        q = self.integrate(self.neutral(), rng.uniform(-0.5, 0.5, self.nv))
        pin.computeJointJacobians(self.pin_model, data, self.full_configuration(q))
        moved = np.zeros(self.nv, dtype=bool)
        for name in frame_names:
            jacobian = pin.getFrameJacobian(self.pin_model, data, self.frame_id(name),
                                            pin.ReferenceFrame.LOCAL)
            if self.coupling is not None:
                jacobian = jacobian.dot(self.coupling.fold)
            moved |= np.any(jacobian != 0, axis=0)
        return tuple(name for name, slot in self.joint_slots.items() if moved[slot.idx_v])

    @property
    def nq(self) -> int:
        """Size of the configuration q, mimic joints left out."""
        return self.coupling.nq if self.coupling else self.pin_model.nq

    @property
    def nv(self) -> int:
        """Size of the generalized velocity v (6 + n with a floating base, n independent)."""
        return self.coupling.nv if self.coupling else self.pin_model.nv

    @property
    def root_joint_id(self) -> int:
        """Pinocchio joint the root link moves with (the free flyer, or the universe)."""
        return 1 if self.floating_base else 0

    def neutral(self) -> np.ndarray:
        """Neutral configuration q: base at the origin, every joint at zero."""
        full = pin.neutral(self.pin_model)
        return full[self.coupling.q_keep] if self.coupling else full

    def full_configuration(self, q: np.ndarray) -> np.ndarray:
        """Pinocchio's configuration of q (followers set from their leaders); a copy."""
        return self.coupling.expand_q(q).copy() if self.coupling else np.array(q, dtype=float)

    def full_velocity(self, v: np.ndarray) -> np.ndarray:
        """Pinocchio's velocity of v (followers set from their leaders); a copy."""
        return self.coupling.expand_v(v).copy() if self.coupling else np.array(v, dtype=float)

    def integrate(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Return the configuration reached from q along velocity v in unit time (manifold)."""
        full = pin.integrate(self.pin_model, self.full_configuration(q), self.full_velocity(v))
        return full[self.coupling.q_keep] if self.coupling else full

    def frame_id(self, name: str, role: str = 'frame') -> int:
        """Return the frame index of a name: the link of that name first, else its one frame."""
        return self._frames.frame_id(name, role)

    def root_from_frame(self, name: str, role: str = 'frame') -> pin.SE3:
        """Placement `root_M_frame` of a frame rigidly attached to the root link."""
        frame = self.pin_model.frames[self.frame_id(name, role)]
        if frame.parentJoint != self.root_joint_id:
            mover = self.pin_model.names[frame.parentJoint]
            raise FrameError(
                f'{role.capitalize()} "{name}" is moved by joint "{mover}"; '
                f'the base frame must be fixed to the root link "{self.root_link}"')
        return frame.placement

    def _classify_joints(self, joint_types: dict) -> None:
        mimic = []
        followers = self.coupling.follower_names if self.coupling else ()
        for joint_id in range(self.root_joint_id + 1, self.pin_model.njoints):
            joint = self.pin_model.joints[joint_id]
            name = self.pin_model.names[joint_id]
            if joint.shortname() == 'JointModelMimic' or name in followers:
                mimic.append(name)
            elif joint.nv == 1 and joint.nq in (1, 2):
                kind = JointKind.SCALAR if joint.nq == 1 else JointKind.UNBOUNDED
                self.joint_slots[name] = JointSlot(name, kind, *self._independent(joint))
            else:
                urdf_type = joint_types.get(name, joint.shortname())
                raise ModelError(
                    f'joint "{name}" is a {urdf_type} joint with {joint.nv} degrees of freedom; '
                    f'sensor_msgs/JointState drives only {", ".join(ONE_DOF_TYPES)} joints')
        self.mimic_joint_names = tuple(mimic)

    def _independent(self, joint) -> tuple:
        """(idx_q, idx_v) of a joint in the independent coordinates."""
        if self.coupling is None:
            return joint.idx_q, joint.idx_v
        return self.coupling.independent_q[joint.idx_q], self.coupling.independent_v[joint.idx_v]


def _build(xml: str, floating_base: bool, mimic: bool) -> pin.Model:
    """Build with Pinocchio; a refusal becomes one line in the URDF parser's own words."""
    root = (pin.JointModelFreeFlyer(),) if floating_base else ()
    with _stderr_lines() as parser_lines:
        try:
            return pin.buildModelFromXML(xml, *root, mimic=mimic)
        except (ValueError, RuntimeError) as error:
            failure = error
    raise ModelError(f'Pinocchio cannot build the model: {_one_line(failure, parser_lines)}')


def _one_line(error: Exception, parser_lines: list) -> str:
    """Return a Pinocchio error's message without C++ locations, urdfdom's reason first."""
    text = str(error)
    if 'message:' in text:
        text = text.split('message:', 1)[1]
    words = ' '.join(line.strip() for line in text.splitlines() if line.strip())
    reasons = [line.split('Error:', 1)[1].strip() for line in parser_lines
               if line.strip().startswith('Error:')]
    return f'{reasons[0]} ({words})' if reasons else words


@contextlib.contextmanager
def _stderr_lines():
    """Capture what C++ writes to file descriptor 2 (urdfdom's reasons); pass it on after."""
    lines: list = []
    with tempfile.TemporaryFile(mode='w+b') as capture:
        saved = os.dup(2)
        os.dup2(capture.fileno(), 2)
        try:
            yield lines
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            capture.seek(0)
            text = capture.read().decode(errors='replace')
            lines.extend(text.splitlines())
            if text and not any(line.strip().startswith('Error:') for line in lines):
                os.write(2, text.encode())


def _joints_to_visit_late(description: UrdfDescription) -> set:
    """
    Joints whose subtree holds a mimic joint whose leader lies outside that subtree.

    Pinocchio needs each mimic leader built before its follower, and builds sibling joints in
    name order; renaming these joints to sort last puts every leader first.
    """
    if not description.mimics:
        return set()
    children = {}
    for joint in description.root.findall('joint'):
        parent, child = joint.find('parent'), joint.find('child')
        if parent is not None and child is not None:
            children.setdefault(parent.get('link'), []).append(
                (joint.get('name'), child.get('link')))
    late = set()
    for joint, link in (pair for pairs in children.values() for pair in pairs):
        subtree = _subtree_joints(joint, link, children)
        if any(follower in subtree and tag.leader not in subtree
               for follower, tag in description.mimics.items()):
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
