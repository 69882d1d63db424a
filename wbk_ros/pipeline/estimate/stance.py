# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
Where each contact's stance comes from: one strategy, chosen once per configuration.

`FixedStance` holds every contact in contact; `WrenchStance` takes the soles' measured wrenches
(and owns their decoding and staleness); `EffortStance` estimates the forces from the joint
efforts. The two that measure forces pass them through a Schmitt trigger.
"""

from dataclasses import dataclass
import math
from typing import Callable, Optional

import numpy as np

from wbk_ros.core import (
    ConfigError,
    ContactDetection,
    FrameError,
    Kinematics,
    NonFiniteError,
    RobotModel,
    RobotState,
    StateError,
)
from wbk_ros.core.contacts import (
    default_thresholds,
    forces_from_efforts,
    IN_CONTACT,
    StanceTrigger,
)
from wbk_ros.pipeline.config.parameters import Config
from wbk_ros.wire.inputs import WrenchReader


def thresholds(model: RobotModel, config: Config) -> tuple:
    """
    Return the (on, off) trigger thresholds [N] in use: explicit, or derived from the mass.

    ConfigError where the pair, derived values included, leaves no hysteresis (off >= on), or
    where a threshold left at 0 cannot be derived (a model without mass).
    """
    count = len(config.contact_frames)
    mass = model.mass
    on, off = config.contact_force_on, config.contact_force_off
    if not (on and off) and not mass > 0:
        raise ConfigError(f'model "{model.name}" has no mass (no <inertial> in its URDF): set '
                          'contact_force_on and contact_force_off explicitly')
    derived_on, derived_off = default_thresholds(mass, count)
    if (off or derived_off) >= (on or derived_on):
        on_text = f'{on:g} N' if on else f'derived {derived_on:.1f} N'
        off_text = f'{off:g} N' if off else f'derived {derived_off:.1f} N'
        raise ConfigError(f'parameter "contact_force_off" ({off_text}) must be below '
                          f'"contact_force_on" ({on_text}) for model "{model.name}"')
    return on or derived_on, off or derived_off


class StanceSource:
    """Each contact's state at an update: 1 in contact, 0 not, 2 unknown."""

    measures_forces = False
    """Normal forces are measured or estimated (and published); else every contact stands."""
    reads_efforts = False
    """The joint states' efforts are read (and held per joint) for this strategy."""
    force_on = force_off = math.nan
    """The trigger's thresholds [N]; NaN where no force is judged."""
    stale_count = 0
    """Measurements that went stale (wrenches older than odom_timeout)."""

    def __init__(self, count: int, states: np.ndarray):
        self.count = count
        self.states = states
        """(count,) uint8 states of the last update, updated in place."""

    def judge(self, k: Kinematics, state: RobotState, joint_stamp_ns: int) -> tuple:
        """Judge the states at this update: return them as a tuple, `states` updated too."""
        raise NotImplementedError

    normal_forces: Optional[np.ndarray] = None
    """Normal force [N] along world +z of each contact at the last update; NaN unknown."""

    def forget(self) -> None:
        """Time ran back: what was held is no evidence any more."""

    def unknown_reason(self, i: int, state: RobotState, joint_stamp_ns: Optional[int]) -> str:
        """Say why contact i is unknown now (for diagnostics)."""
        return 'unknown'

    def retune(self, config: Config) -> None:
        """Take new thresholds and timeouts, keeping each contact's state."""

    def take_states(self, previous: 'StanceSource') -> None:
        """Keep the states `previous` (the same strategy on the same frames) held."""
        self.states[:] = previous.states


class FixedStance(StanceSource):
    """Every contact frame is in contact, always."""

    def __init__(self, model: RobotModel, config: Config):
        count = len(config.contact_frames)
        super().__init__(count, np.full(count, IN_CONTACT, dtype=np.uint8))
        self.model, self.frames = model, tuple(config.contact_frames)
        self._all_in_contact = (IN_CONTACT,) * count

    def judge(self, k: Kinematics, state: RobotState, joint_stamp_ns: int) -> tuple:
        """Return all in contact."""
        return self._all_in_contact


class ForceStance(StanceSource):
    """Stance from a normal force per contact through a Schmitt trigger (on above, off below)."""

    measures_forces = True

    def __init__(self, model: RobotModel, config: Config):
        self.model = model
        self.trigger = StanceTrigger(len(config.contact_frames), *thresholds(model, config))
        super().__init__(len(config.contact_frames), self.trigger.states)
        self.frames = tuple(config.contact_frames)
        self.force_on, self.force_off = self.trigger.force_on, self.trigger.force_off
        self.normal_forces = np.full(self.count, math.nan)

    def judge(self, k: Kinematics, state: RobotState, joint_stamp_ns: int) -> tuple:
        """Update the forces, then the trigger."""
        return tuple(self.trigger.update(self._forces(k, state, joint_stamp_ns)).tolist())

    def _forces(self, k: Kinematics, state: RobotState, joint_stamp_ns: int) -> list:
        """Write normal_forces; return them as a list, None where unknown."""
        raise NotImplementedError

    def forget(self) -> None:
        """Every contact is unknown until a new force comes, with no state to resume."""
        self.trigger.forget()

    def take_states(self, previous: 'StanceSource') -> None:
        """Keep each contact's state and the state it resumes."""
        super().take_states(previous)
        self.trigger.last_known = list(previous.trigger.last_known)

    def retune(self, config: Config) -> None:
        """Apply the thresholds to the next force; each contact keeps its state."""
        trigger = self.trigger
        trigger.force_on, trigger.force_off = self.force_on, self.force_off = thresholds(
            self.model, config)


@dataclass
class _HeldWrench:
    """The last wrench of one contact: the force on the robot in a model frame, and its stamp."""

    frame_id: int
    force: np.ndarray
    stamp_ns: int
    stale: bool = False
    """Counted once as stale; a newer wrench clears it."""


class WrenchStance(ForceStance):
    """Stance from each contact's measured WrenchStamped, held until it goes stale."""

    def __init__(self, model: RobotModel, config: Config):
        super().__init__(model, config)
        self.stale_count = 0
        """Wrenches that went stale (older than odom_timeout against the joint state)."""
        self._stale_after_ns = int(config.odom_timeout * 1e9)
        self._index = {frame: i for i, frame in enumerate(self.frames)}
        self._readers = [WrenchReader() for _ in self.frames]
        self._wrenches: list = [None] * self.count
        self._refused: list = [None] * self.count
        """The reason the last wrench of each contact was refused; None once one is good."""
        self._frame_ids: dict = {'': None}
        """Wrench frame_id -> Pinocchio frame; '' means the contact frame itself."""
        self._contact_ids = [model.frame_id(frame, 'contact frame') for frame in self.frames]

    def take_wrench(self, frame: str, data: bytes, clock_ns: Callable[[], int]) -> None:
        """
        Hold a serialized WrenchStamped for contact `frame`; StateError or FrameError if unfit.

        An unfit wrench makes its contact unknown until a good one comes; a wrench for a frame
        that is no contact (any more) is ignored.
        """
        i = self._index.get(frame)
        if i is None:
            return
        self._wrenches[i] = None
        try:
            msg = self._readers[i].read(data)
            if not all(map(math.isfinite, msg.force)):
                raise NonFiniteError(f'wrench for contact "{frame}" contains NaN or Inf')
            frame_id = self._frame_id(msg.frame_id, i)
        except FrameError:
            self._refused[i] = 'wrench_unknown_frame'
            raise
        except StateError as error:
            self._refused[i] = f'wrench_{error.reason}'
            raise
        stamp_ns = msg.sec * 1_000_000_000 + msg.nanosec or clock_ns()
        self._refused[i] = None
        self._wrenches[i] = _HeldWrench(frame_id, np.array(msg.force), stamp_ns)

    def _frame_id(self, frame_id: str, i: int) -> int:
        """Return the model frame of a wrench's frame_id ('' is the contact frame)."""
        if frame_id in self._frame_ids:
            found = self._frame_ids[frame_id]
            return self._contact_ids[i] if found is None else found
        found = self._frame_ids[frame_id] = self.model.frame_id(frame_id, 'wrench frame')
        return found

    def _forces(self, k: Kinematics, state: RobotState, joint_stamp_ns: int) -> list:
        forces = self.normal_forces
        oldest = joint_stamp_ns - self._stale_after_ns
        newest = joint_stamp_ns + self._stale_after_ns
        for i, held in enumerate(self._wrenches):
            if held is not None and not oldest <= held.stamp_ns <= newest:
                if not held.stale:
                    held.stale = True
                    self.stale_count += 1
                held = None
            forces[i] = (math.nan if held is None
                         else float(k.frame_rotation(held.frame_id)[2].dot(held.force)))
        return [None if math.isnan(force) else force for force in forces]

    def forget(self) -> None:
        """Drop the held wrenches: their contacts are unknown until new ones."""
        self._wrenches = [None] * self.count
        super().forget()

    def unknown_reason(self, i: int, state: RobotState, joint_stamp_ns: Optional[int]) -> str:
        """Say why contact i has no usable wrench."""
        held = self._wrenches[i]
        if self._refused[i] is not None:
            return f'wrench refused ({self._refused[i]})'
        if held is None or joint_stamp_ns is None:
            return 'no wrench'
        age = (joint_stamp_ns - held.stamp_ns) * 1e-9
        if age < 0:
            return f'wrench {-age:.3f} s newer than the joint state'
        return f'no wrench for {age:.3f} s'

    def retune(self, config: Config) -> None:
        """Take new thresholds and staleness; held wrenches and states stay."""
        super().retune(config)
        self._stale_after_ns = int(config.odom_timeout * 1e9)


class EffortStance(ForceStance):
    """Stance from contact forces that explain the joint efforts quasi-statically."""

    reads_efforts = True

    def __init__(self, model: RobotModel, config: Config):
        super().__init__(model, config)
        self._rows = config.contact_model.rows
        self.chain_joints = model.joints_moving(self.frames)
        """The joints whose efforts the forces need: those that move some contact frame."""
        self._chain_slots = None

    def unknown_reason(self, i: int, state: RobotState, joint_stamp_ns: Optional[int]) -> str:
        """Name the joints of the contact chains whose latest input carried no effort."""
        missing = state.joints_without_effort(self._slots(state))
        if not missing:
            return 'no joint state with efforts yet'
        return f'no effort for {len(missing)} joints: {" ".join(missing)}'

    def _slots(self, state: RobotState):
        if self._chain_slots is None:
            self._chain_slots = state.slots_of(self.chain_joints)
        return self._chain_slots

    def retune(self, config: Config) -> None:
        """Take new thresholds and contact model; states stay."""
        super().retune(config)
        self._rows = config.contact_model.rows

    def _forces(self, k: Kinematics, state: RobotState, joint_stamp_ns: int) -> list:
        forces = self.normal_forces
        if not self.count or not state.efforts_known(self._slots(state)):
            forces[:] = math.nan
            return [None] * self.count
        forces_from_efforts(k.stacked_aligned_contact_jacobian(), self._rows,
                            k.nonlinear_effects(), state.tau, forces)
        return forces.tolist()


def check_thresholds(model: RobotModel, config: Config) -> None:
    """Raise ConfigError where the detection judges forces and its thresholds do not fit."""
    if STRATEGIES.get(config.contact_detection) is not None and config.contact_frames:
        thresholds(model, config)


STRATEGIES = {ContactDetection.WRENCH: WrenchStance, ContactDetection.EFFORT: EffortStance}


def stance_source(model: RobotModel, config: Config,
                  previous: Optional[StanceSource] = None) -> StanceSource:
    """
    Return the strategy `contact_detection` names, for the configured contact frames.

    `previous`, the source of the configuration before, is kept (retuned) where the model, the
    contact frames and the detection are the same: a threshold change keeps every state. For
    another model of the same contact frames and detection (a changed description), the new
    source starts from the states `previous` held.
    """
    strategy = STRATEGIES.get(config.contact_detection, FixedStance)
    same = (previous is not None and type(previous) is strategy
            and previous.frames == tuple(config.contact_frames))
    if same and previous.model is model:
        previous.retune(config)
        return previous
    source = FixedStance(model, config) if strategy is FixedStance else strategy(model, config)
    if same:
        source.take_states(previous)
    return source
