# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
The held robot state (q, v), assembled by name from base odometry and joint messages.

Each message's values are checked and written in one compiled call (`_merge.c`); where the
helper was not built (a source tree imported as it is) numpy does the same.
"""

from dataclasses import dataclass, field
import functools
from typing import Callable, Optional, Sequence

import numpy as np
import pinocchio as pin

from wbk_ros.core.errors import (
    ConfigError,
    DuplicateNameError,
    LengthMismatchError,
    NoKnownJointsError,
)
from wbk_ros.core.input_values import (
    check_values,
    flat_values,
    MAX_MAGNITUDE,
    merge_joints,
    QUATERNION_NORM_TOLERANCE,
    unit_quaternion,
    ZERO_NORM,
)
from wbk_ros.core.model import JointKind, RobotModel

try:
    from wbk_ros.core import _merge
except ImportError:
    _merge = None

MAX_CACHED_LAYOUTS = 32
"""Distinct name lists remembered; real publishers send one or a few."""


@dataclass(frozen=True)
class JointUpdate:
    """What one joint message did: the names it carried that the model does not drive."""

    unknown: tuple
    """Names that are not joints of the model (ignored)."""
    mimic: tuple
    """Names of mimic joints (ignored: they follow their leader)."""
    slots: object = field(default=(), compare=False)
    """The model's joints the message set (slot index or slice): where estimates go."""


Index = 'slice | np.ndarray'
"""Positions in an array: a slice where they run contiguously (cheaper to index), else indices."""


@dataclass(frozen=True)
class _NameLayout:
    """Precomputed index maps from one message name list into q, v and the known-flags."""

    size: int
    maps: tuple
    """(scalar_from, scalar_to, cos_from, cos_to, v_from, v_to), intp arrays: the message's
    positions of scalar joints into q, of continuous joints into q's (cos, sin) pairs, and of
    every joint into v."""
    slots: Index
    drives_joints: bool
    """The message names at least one joint of the model."""
    update: JointUpdate


class RobotState:
    """
    Configuration q and velocity v of a model, updated from partial inputs by name.

    q[0:7]: base position [m] in the world and unit quaternion [qx, qy, qz, qw];
    v[0:6]: base linear [m/s] and angular [rad/s] velocity expressed in the base (root) frame,
    the nav_msgs/Odometry twist convention. Joint entries follow Pinocchio's layout.
    """

    def __init__(self, model: RobotModel, base_frame: Optional[str] = None):
        self.model = model
        self.q = model.neutral()
        self.v = np.zeros(model.nv)
        self.tau = np.zeros(model.nv)
        """Joint efforts [N m or N] in v's layout (the base rows stay 0), when given."""
        self._slot_names = model.joint_names
        self._slot_index = {name: i for i, name in enumerate(self._slot_names)}
        self._position_known = np.zeros(len(self._slot_names), dtype=bool)
        self._velocity_known = np.zeros(len(self._slot_names), dtype=bool)
        self._joints_complete = not self._slot_names
        self._velocities_complete = not self._slot_names
        self._effort_known = np.zeros(len(self._slot_names), dtype=bool)
        self._efforts_complete = not self._slot_names
        self._mimic = frozenset(model.mimic_joint_names)
        self._layouts: dict = {}
        self._last_layout: tuple = (None, None)
        """(names, layout) of the last tuple of names: a reader hands the same tuple again."""
        self.base_known = not model.floating_base
        self.twist_covariance: Optional[np.ndarray] = None
        """6 x 6 covariance of the base twist in the root frame, from odometry that gave it."""
        self.velocity_variance = np.zeros(model.nv)
        """Each joint velocity's noise variance in v's layout (the base rows 0), where known."""
        self._set_base_frame(base_frame or model.root_link)

    def _set_base_frame(self, base_frame: str) -> None:
        self.base_frame = base_frame
        root_M_base = self.model.root_from_frame(base_frame)
        self._base_is_root = root_M_base.isIdentity()
        self._base_M_root = root_M_base.inverse()
        self._base_twist_to_root = root_M_base.action.copy()

    def rebase(self, base_frame: Optional[str]) -> None:
        """Take odometry of another base frame: joint values are kept, the base is forgotten."""
        self._set_base_frame(base_frame or self.model.root_link)
        self.forget_base()

    def take_values(self, previous: 'RobotState') -> None:
        """
        Keep what `previous`, the state of the model before, held where this model has it.

        Joints of the same name and kind keep their position, velocity and effort (and whether
        each is known); the base its pose and twist where both bases float from the same frame.
        """
        model, old = self.model, previous.model
        for name, slot in model.joint_slots.items():
            before = old.joint_slots.get(name)
            if before is None or before.kind is not slot.kind:
                continue
            width = 1 if slot.kind is JointKind.SCALAR else 2
            self.q[slot.idx_q:slot.idx_q + width] = previous.q[before.idx_q:before.idx_q + width]
            self.v[slot.idx_v], self.tau[slot.idx_v] = previous.v[before.idx_v], previous.tau[
                before.idx_v]
            i, j = self._slot_index[name], previous._slot_index[name]
            self._position_known[i] = previous._position_known[j]
            self._velocity_known[i] = previous._velocity_known[j]
            self._effort_known[i] = previous._effort_known[j]
        self._joints_complete = bool(self._position_known.all())
        self._velocities_complete = bool(self._velocity_known.all())
        self._efforts_complete = bool(self._effort_known.all())
        if (model.floating_base and old.floating_base and previous.base_known
                and previous.base_frame == self.base_frame):
            self.q[:7], self.v[:6] = previous.q[:7], previous.v[:6]
            self.twist_covariance, self.base_known = previous.twist_covariance, True

    def forget_base(self) -> None:
        """Drop the base pose and twist (a floating base waits for new odometry)."""
        self.base_known = not self.model.floating_base

    @property
    def missing_joints(self) -> tuple:
        """Movable joints whose position has not arrived yet."""
        return tuple(n for n, known in zip(self._slot_names, self._position_known) if not known)

    @property
    def joints_without_velocity(self) -> tuple:
        """Movable joints whose latest input carried no velocity."""
        return tuple(n for n, known in zip(self._slot_names, self._velocity_known) if not known)

    @property
    def joints_complete(self) -> bool:
        """Every movable joint's position has arrived."""
        return self._joints_complete

    @property
    def joint_velocities_complete(self) -> bool:
        """Every movable joint's latest input carried a velocity (the base aside)."""
        return self._velocities_complete

    def slots_of(self, names) -> np.ndarray:
        """Return the slot indices of movable joints by name (for the effort queries)."""
        return np.array([self._slot_index[name] for name in names], dtype=np.intp)

    def efforts_known(self, slots: np.ndarray) -> bool:
        """Tell whether the latest input of every joint in `slots` carried an effort."""
        return self._efforts_complete or bool(self._effort_known[slots].all())

    def joints_without_effort(self, slots: np.ndarray) -> tuple:
        """Return the joints of `slots` whose latest input carried no effort."""
        return tuple(self._slot_names[i] for i in slots if not self._effort_known[i])

    @property
    def base_from_root(self) -> Optional[np.ndarray]:
        """Return the twist transform (6 x 6) from root joint to `base_frame`; None if the same."""
        return None if self._base_is_root else self._base_M_root.action

    @property
    def has_velocity(self) -> bool:
        """Tell whether every joint's latest input carried a velocity and the base is known."""
        return self.base_known and self._velocities_complete

    def set_base(self, position: Sequence[float], orientation: Sequence[float],
                 linear: Sequence[float], angular: Sequence[float],
                 twist_covariance: Sequence[float] = ()) -> None:
        """
        Set the base from odometry: pose of `base_frame` in the world, twist in `base_frame`.

        position [m], orientation [qx, qy, qz, qw], linear [m/s] and angular [rad/s] velocity
        expressed in `base_frame`, as nav_msgs/Odometry carries them; `twist_covariance` its
        row-major 6 x 6 covariance, where given (kept in the root frame, `twist_covariance`).
        """
        if (len(position), len(orientation), len(linear), len(angular)) != (3, 4, 3, 3):
            raise LengthMismatchError('base pose needs 3 + 4 values and twist 3 + 3')
        self.set_base_values((*position, *orientation, *linear, *angular), twist_covariance)

    def set_base_values(self, values: Sequence[float],
                        twist_covariance: Sequence[float] = ()) -> None:
        """Do set_base from the 13 values (position, orientation, linear, angular) in a row."""
        if not self.model.floating_base:
            raise ConfigError(f'model "{self.model.name}" has a fixed base; it takes no odometry')
        if len(values) != 13:
            raise LengthMismatchError('base pose needs 3 + 4 values and twist 3 + 3')
        if not (self._base_is_root and _merge is not None and not _merge.root(
                values, self.q, self.v, MAX_MAGNITUDE, ZERO_NORM, QUATERNION_NORM_TOLERANCE)):
            self._set_base_values(tuple(values))
        if len(twist_covariance) == 36:
            covariance = np.array(twist_covariance).reshape(6, 6)
            if not self._base_is_root:
                to_root = self._base_twist_to_root
                covariance = to_root.dot(covariance).dot(to_root.T)
            self.twist_covariance = covariance
        self.base_known = True

    def set_root(self, pose: np.ndarray, twist: np.ndarray, twist_covariance: np.ndarray) -> None:
        """
        Set the root joint's pose [x y z qx qy qz qw] in the world and twist in the root frame.

        For a base estimated here (already checked): no conversion from `base_frame`.
        """
        self.q[0:7] = pose
        self.v[0:6] = twist
        self.twist_covariance = twist_covariance
        self.base_known = True

    def base_taker(self, layout: tuple) -> Optional[Callable]:
        """
        Return take(data) for base odometry laid out as `layout` says, or None.

        `layout` is a reader's (offsets, frame bytes, child bytes) of the last odometry, taken.
        take writes the base pose and twist of a message in one compiled call and returns its
        stamp [ns]; None, changing nothing, for bytes laid out otherwise, a zero stamp or a
        refused pose. The caller then sets base_known. Offered where the odometry's base is
        the root joint (no transform between them) and the helper is built.
        """
        if _merge is None or not self._base_is_root or not self.model.floating_base:
            return None
        offsets, frame, child = layout
        return functools.partial(_merge.repeat_root, offsets, frame, child, memoryview(self.q),
                                 memoryview(self.v), MAX_MAGNITUDE, ZERO_NORM,
                                 QUATERNION_NORM_TOLERANCE)

    def _set_base_values(self, values: tuple) -> None:
        """Check and write base pose and twist (13 values) without the compiled helper."""
        check_values(values, 'base pose or twist')
        pose = (*values[:3], *unit_quaternion(*values[3:7]))
        if self._base_is_root:
            self.q[0:7] = pose
            self.v[0:6] = values[7:]
        else:
            world_M_base = pin.XYZQUATToSE3(np.array(pose))
            self.q[0:7] = pin.SE3ToXYZQUAT(world_M_base * self._base_M_root)
            self.v[0:6] = self._base_twist_to_root @ np.array(values[7:])

    def set_joints(self, names: Sequence[str], positions: Sequence[float] = (),
                   velocities: Sequence[float] = (),
                   efforts: Optional[Sequence[float]] = None) -> JointUpdate:
        """
        Merge joint positions [rad or m] and velocities by name; empty arrays are absent.

        Efforts are merged too where given (None: not looked at, as when nothing uses them).
        Continuous joints enter q as (cos, sin); mimic joints are ignored (they follow their
        leader). The whole message is refused, changing nothing, if any array is malformed, a
        name is given twice, or no name is a joint the model drives (a model without joints
        takes any message, so a joint state still triggers an update).
        """
        layout = self._layout(names)
        if not layout.drives_joints and self._slot_names:
            raise NoKnownJointsError(
                f'none of the {layout.size} joint names is a joint of model "{self.model.name}"',
                layout.update.unknown)
        pos = flat_values(positions, layout.size, 'position')
        vel = flat_values(velocities, layout.size, 'velocity')
        if efforts is not None:
            efforts = flat_values(efforts, layout.size, 'effort')
            check_values(efforts, 'joint effort')
        if (_merge.joints(pos, vel, *layout.maps, self.q, self.v, MAX_MAGNITUDE)
                if _merge is not None else merge_joints(pos, vel, layout.maps, self.q, self.v)):
            check_values(pos, 'joint position')
            check_values(vel, 'joint velocity')
        if efforts is not None:
            self._set_efforts(layout, efforts or None)
        if pos and not self._joints_complete:
            self._position_known[layout.slots] = True
            self._joints_complete = bool(np.logical_and.reduce(self._position_known))
        if vel:
            if not self._velocities_complete:
                self._velocity_known[layout.slots] = True
                self._velocities_complete = bool(np.logical_and.reduce(self._velocity_known))
        else:
            self._velocity_known[layout.slots] = False
            self._velocities_complete = False
        return layout.update

    def velocities_estimated(self, slots) -> None:
        """Count the velocities of the joints `slots` known: an estimate was written into v."""
        self._velocity_known[slots] = True
        self._velocities_complete = bool(np.logical_and.reduce(self._velocity_known))

    def repeat_taker(self, names: tuple, layout: tuple) -> Optional[Callable]:
        """
        Return take(data, last_ns) for joint messages of `names` laid out as `layout` says.

        `layout` is a reader's (offsets, name bytes) of the last such message; the arrays are
        bound as memoryviews, whose buffers cost a call half what a numpy array's do. take
        merges a message's positions and velocities in one compiled call and returns ((sec,
        nanosec), stamp_ns); it returns None, changing nothing, for bytes laid out otherwise, a
        zero stamp or one before last_ns, or a refused value. Offered only where taking such a
        message changes nothing but q and v: the name list was taken before, every joint's
        position and velocity are known; None otherwise (or without the compiled helper).
        """
        taken = self._layouts.get(names)
        if (_merge is None or taken is None or not taken.drives_joints
                or not (self._joints_complete and self._velocities_complete)):
            return None
        offsets, name_bytes = layout
        arrays = (memoryview(array) for array in (*taken.maps, self.q, self.v))
        return functools.partial(_merge.repeat, offsets, name_bytes, *arrays, MAX_MAGNITUDE)

    def _set_efforts(self, layout: _NameLayout, efforts: Optional[Sequence[float]]) -> None:
        if efforts is None:
            self._effort_known[layout.slots] = False
            self._efforts_complete = False
            return
        _, _, _, _, v_from, v_to = layout.maps
        self.tau[v_to] = np.asarray(efforts, dtype=float)[v_from]
        if not self._efforts_complete:
            self._effort_known[layout.slots] = True
            self._efforts_complete = bool(np.logical_and.reduce(self._effort_known))

    def _layout(self, names: Sequence[str]) -> _NameLayout:
        if names is self._last_layout[0]:
            return self._last_layout[1]
        key = tuple(names)
        layout = self._layouts.get(key)
        if layout is None:
            if len(self._layouts) >= MAX_CACHED_LAYOUTS:
                self._layouts.clear()
            layout = self._layouts[key] = self._build_layout(key)
        if isinstance(names, tuple):
            self._last_layout = (names, layout)
        return layout

    def _build_layout(self, names: tuple) -> _NameLayout:
        slots = self.model.joint_slots
        scalar_from, scalar_to, cos_from, cos_to, v_from, v_to, slot_ids = ([] for _ in range(7))
        unknown, mimic = [], []
        if len(set(names)) != len(names):
            twice = sorted({name for name in names if names.count(name) > 1})
            raise DuplicateNameError(f'joint names given twice: {" ".join(twice)[:200]}')
        for i, name in enumerate(names):
            slot = slots.get(name)
            if slot is None:
                (mimic if name in self._mimic else unknown).append(name)
                continue
            if slot.kind is JointKind.SCALAR:
                scalar_from.append(i)
                scalar_to.append(slot.idx_q)
            else:
                cos_from.append(i)
                cos_to.append(slot.idx_q)
            v_from.append(i)
            v_to.append(slot.idx_v)
            slot_ids.append(self._slot_index[name])
        maps = tuple(np.array(indices, dtype=np.intp)
                     for indices in (scalar_from, scalar_to, cos_from, cos_to, v_from, v_to))
        slots = _index(slot_ids)
        return _NameLayout(len(names), maps, slots, bool(slot_ids),
                           JointUpdate(tuple(unknown), tuple(mimic), slots))


def _index(positions: list) -> Index:
    """Return a slice for a contiguous ascending run of positions, else an index array."""
    if positions and positions == list(range(positions[0], positions[0] + len(positions))):
        return slice(positions[0], positions[0] + len(positions))
    return np.array(positions, dtype=np.intp)
