# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
The input rules, outside any rclpy callback: what wbk_node and wbk_bag both apply.

Bytes in (JointState, Odometry, a description), output bytes to a Sink. Stamps, pairing,
readiness, rate gating, rejections and what a parameter change invalidates all live here; the
node only subscribes and wires, the bag tool only reads and writes.
"""

from dataclasses import dataclass
import functools
import time
from typing import Callable, Optional, Protocol

import numpy as np

from wbk_ros.core import (
    ConfigError,
    FrameError,
    ModelError,
    NoKnownJointsError,
    RobotModel,
    RobotState,
    StaleKinematicsError,
    StateError,
)
from wbk_ros.core.contacts import UNKNOWN
from wbk_ros.pipeline.config.parameters import check_tokens, Config
from wbk_ros.pipeline.encode.encoder import OutputEncoder
from wbk_ros.pipeline.encode.markers import support_of
from wbk_ros.pipeline.encode.outputs import Sink
from wbk_ros.pipeline.estimate.estimator import Estimator
from wbk_ros.pipeline.estimate.result import UpdateResult
from wbk_ros.pipeline.estimate.stance import check_thresholds, WrenchStance
from wbk_ros.pipeline.health.counters import DurationStats, InputHealth
from wbk_ros.pipeline.health.snapshot import ContactsSnapshot, ProcessorSnapshot
from wbk_ros.pipeline.ingest.events import ProcessorListener
from wbk_ros.wire.inputs import JointStateReader, OdometryReader

LOG_THROTTLE = 1.0
KINEMATICS_PARAMETERS = frozenset((
    'links', 'contact_frames', 'contact_model', 'reference_frame', 'publish_jacobians',
    'contact_detection', 'contact_force_on', 'contact_force_off', 'publish_leg_odometry',
    'slip_threshold', 'odom_timeout', 'task_frames', 'publish_drift', 'publish_momentum',
    'markers_rate'))
"""Parameters whose change rebuilds the kinematics, contacts and outputs (the state stays)."""
DOES_NOT_FIT = (FrameError, ConfigError)
"""What check_fits raises: parameters that name frames the model lacks, or thresholds that do
not fit its mass."""
NO_MASS = 'no CoM: the model has no mass'
MAX_STREAMS = 32
"""Joint-state streams (distinct name lists) whose stamps are remembered."""
MAX_REPEATS = 4
"""Streams whose next message is tried in one compiled call before it is read."""
NO_REPEAT = (None, None)
"""No odometry layout known, so no take."""


class Log(Protocol):
    """What the processor logs to: an rclpy logger, or the bag tool's."""

    def info(self, message: str, **kwargs) -> None: ...
    def warning(self, message: str, **kwargs) -> None: ...
    def error(self, message: str, **kwargs) -> None: ...


@dataclass
class _Stream:
    """One joint-state publisher as its name list tells it apart: last stamp and sequence."""

    stamp_ns: int
    sequence: Optional[int]


def guarded(method: Callable) -> Callable:
    """Count and log any unexpected error of an input instead of letting it escape."""
    @functools.wraps(method)
    def run(self, *args):
        try:
            return method(self, *args)
        except Exception as error:  # noqa: B902 - an input must never stop the node
            self.health.events['internal_error'] += 1
            self.log.error(f'{method.__name__} failed: {error!r}',
                           throttle_duration_sec=LOG_THROTTLE)
    return run


class InputProcessor:
    """
    Holds model, state, estimator and encoder, each with what invalidates it.

    The model lives until a new description; the state (joint values, base) with the model, its
    base until `base_frame` changes; estimator and encoder until a kinematics parameter changes.
    The world frame is derived on use, so it follows its parameter at once.

    Data flows one way: bytes in, the held state, its kinematics (the link poses sent at once),
    `Estimator.judge` -> an UpdateResult, which the encoder copies into the other messages and
    every listener receives.
    """

    def __init__(self, config: Config, sink: Sink, clock_ns: Callable[[], int], log: Log,
                 timed: bool = True):
        """
        Start with no model; `clock_ns` replaces zero stamps.

        `timed`: each update's compute time is measured for diagnostics (live); offline it is
        not, so what a run writes depends on its inputs alone.
        """
        self.config = config
        self.sink = sink
        self.clock_ns = clock_ns
        """The clock a zero stamp is replaced with (the node's clock; the bag's log time)."""
        self.log = log
        self.health = InputHealth()
        self.compute = DurationStats(timed)
        self.model: Optional[RobotModel] = None
        self.model_problem = 'robot_description'
        """Why nothing is published ('' once model and parameters fit)."""
        self.state: Optional[RobotState] = None
        self.estimator: Optional[Estimator] = None
        self.encoder: Optional[OutputEncoder] = None
        self.joint_reader = JointStateReader()
        self.listeners: tuple = ()
        """Who is told what happened (ProcessorListener); see add_listener."""
        self._take_wrench = None
        """The wrench strategy's take_wrench, under wrench detection."""
        self.odometry_reader = OdometryReader()
        self.odom_frame: Optional[str] = None
        self.odom_stamp_ns: Optional[int] = None
        self.last_joint_stamp_ns: Optional[int] = None
        self.receipt_ns = 0
        """Steady-clock (or log) time of the last joint state: what caps the markers' rate."""
        self.last_result: Optional[UpdateResult] = None
        """The last update with the base known."""
        self.last_update_ns: Optional[int] = None
        """Receipt time (steady clock, or log time) of the joint state of the last update."""
        self.last_joint_refusal: Optional[tuple] = None
        """(reason, receipt time) of the last joint state refused."""
        self.pending: Optional[tuple] = None
        """Stamp (sec, nanosec) of the joint state the next rate tick publishes."""
        self._streams: dict = {}
        self._last_stream: tuple = (None, None)
        """(names, stream) of the last joint state: a reader hands the same tuple again."""
        self._repeats: tuple = ()
        """(take, stream, layout) of the last streams (RobotState.repeat_taker), newest first."""
        self._base_repeat: tuple = NO_REPEAT
        """(take, layout): RobotState.base_taker's take (None where not offered) for odometry
        laid out as the last one taken."""

    def add_listener(self, listener: ProcessorListener) -> None:
        """Tell `listener` of every event from now on."""
        self.listeners = (*self.listeners, listener)

    @property
    def world_frame(self) -> str:
        """Frame of the outputs: the parameter, else the odometry's frame, else `odom`."""
        return self.config.world_frame or self.odom_frame or 'odom'

    @property
    def ready(self) -> bool:
        """Model, parameters and inputs allow publishing the held state."""
        state = self.state
        if self.encoder is None:
            return False
        if self.config.require_all_joints and not state.joints_complete:
            return False
        return state.base_known

    def use_model(self, model: RobotModel) -> None:
        """Take a new model: new state and outputs; DOES_NOT_FIT if the parameters do not fit."""
        if self.encoder is not None:
            self.encoder.retire()
        self.model, self.state, self.estimator, self.encoder = model, None, None, None
        self._take_wrench = None
        self.last_joint_stamp_ns = self.odom_stamp_ns = None
        self.pending = None
        self._streams, self._last_stream, self._repeats = {}, (None, None), ()
        self._base_repeat = NO_REPEAT
        try:
            check_fits(model, self.config)
        except DOES_NOT_FIT as error:
            self.model_problem = str(error)
            raise
        self.state = RobotState(model, self.config.base_frame or None)
        if not model.mass > 0:
            self.log.warning(f'model "{model.name}" has no mass (no <inertial> in its URDF): '
                             'the CoM is not published')
        self._build_outputs()
        self.log.info(f'model "{model.name}": nq={model.nq} nv={model.nv} '
                      f'{len(self.estimator.kinematics.link_names)} links, '
                      f'contacts {list(self.config.contact_frames)}')
        for listener in self.listeners:
            listener.on_model(model)

    def reconfigure(self, config: Config, changed: set) -> None:
        """Apply new parameters, rebuilding only what the changed ones invalidate."""
        self.config = config
        if self.model is None:
            return
        if self.state is None:
            try:
                self.use_model(self.model)
            except DOES_NOT_FIT as error:
                self.log.error(f'model "{self.model.name}" does not fit the parameters: {error}')
            return
        if 'base_frame' in changed:
            self.state.rebase(config.base_frame or None)
            self.odom_stamp_ns, self._base_repeat = None, NO_REPEAT
        if not KINEMATICS_PARAMETERS.isdisjoint(changed):
            self._build_outputs()

    def _build_outputs(self) -> None:
        config, old = self.config, self.encoder
        self.estimator = estimator = Estimator(self.model, config, self.estimator)
        self.encoder = OutputEncoder(estimator, self.sink, config)
        stance = estimator.stance
        if stance.reads_efforts != self.joint_reader.with_efforts:
            self.joint_reader = JointStateReader(with_efforts=stance.reads_efforts)
            self._repeats = ()
        if estimator.contacts.with_leg_odometry != self.odometry_reader.with_twist_covariance:
            self.odometry_reader = OdometryReader(estimator.contacts.with_leg_odometry)
            self._base_repeat = NO_REPEAT
        self._take_wrench = stance.take_wrench if isinstance(stance, WrenchStance) else None
        if old is not None:
            old.retire(keep=self.encoder.own_outputs)
        self.last_result = None
        self.model_problem = ''

    @guarded
    def on_description(self, xml: str) -> None:
        """Build the model of a robot_description message; a bad one keeps the old model."""
        try:
            model = RobotModel.from_xml(xml, self.config.floating_base)
        except ModelError as error:
            self.refuse_description(str(error))
            return
        try:
            self.use_model(model)
        except DOES_NOT_FIT as error:
            self.log.error(f'model "{model.name}" does not fit the parameters: {error}')

    def refuse_description(self, reason: str) -> None:
        """Count and log a refused description."""
        self.health.events['description_rejected'] += 1
        kept = f'; keeping model "{self.model.name}"' if self.model else ''
        self.log.error(f'robot_description refused: {reason}{kept}')

    @guarded
    def on_odometry(self, data: bytes, receipt_ns: Optional[int] = None) -> None:
        """Take a serialized nav_msgs/Odometry received at `receipt_ns` (steady clock; now)."""
        self.health.odometry.tick(time.monotonic_ns() if receipt_ns is None else receipt_ns)
        state = self.state
        if state is None or not self.config.floating_base:
            return
        take = self._base_repeat[0]
        if take is not None:
            stamp_ns = take(data)
            if stamp_ns is not None:
                state.base_known = True
                self._took_base(stamp_ns)
                return
        try:
            msg = self.odometry_reader.read(data)
            if msg.child_frame_id != state.base_frame:
                self._reject('wrong_child_frame', f'odometry child_frame_id '
                             f'"{msg.child_frame_id}" is not the base frame "{state.base_frame}"')
                return
            state.set_base_values(msg.values, msg.twist_covariance)
        except StateError as error:
            self._reject(error.reason, f'odometry refused: {error}')
            return
        stamp_ns = msg.sec * 1_000_000_000 + msg.nanosec
        if stamp_ns == 0:
            self.health.events['zero_stamp'] += 1
            stamp_ns = self.clock_ns()
        self.odom_frame = msg.frame_id or None
        self._repeat_base_later(state)
        self._took_base(stamp_ns)

    def _repeat_base_later(self, state: RobotState) -> None:
        """Let the next odometry laid out like this one be taken in one call (a new layout)."""
        layout = self.odometry_reader.repeat_layout()
        if layout != self._base_repeat[1]:
            self._base_repeat = (state.base_taker(layout), layout)

    def _took_base(self, stamp_ns: int) -> None:
        """Pair the base odometry taken with the next joint states; tell the listeners."""
        self.odom_stamp_ns = stamp_ns
        for listener in self.listeners:
            listener.on_base(stamp_ns)

    @guarded
    def on_joint_state(self, data: bytes, receipt_ns: Optional[int] = None,
                       sequence: Optional[int] = None) -> None:
        """
        Take a serialized sensor_msgs/JointState received at `receipt_ns` (steady clock; now).

        `sequence` is its publisher's sequence number where the transport gives one: gaps in it
        are joint states lost before they were taken. The node subscribes this method itself,
        with the bytes alone: a callback frame less per message.
        """
        if receipt_ns is None:
            receipt_ns = time.monotonic_ns()
        self.health.joint_states.tick(receipt_ns)
        self.receipt_ns = receipt_ns
        state = self.state
        if state is None:
            return
        if sequence is None:
            for take, stream, _ in self._repeats:
                taken = take(data, stream.stamp_ns)
                if taken is not None:
                    stream.stamp_ns = taken[1]
                    self._took_joints(*taken)
                    return
        try:
            msg = self.joint_reader.read(data)
        except StateError as error:
            self._refuse_joint_state(error, receipt_ns)
            return
        stamp = (msg.sec, msg.nanosec)
        stamp_ns = msg.sec * 1_000_000_000 + msg.nanosec
        if stamp_ns == 0:
            self.health.events['zero_stamp'] += 1
            stamp_ns = self.clock_ns()
            stamp = divmod(stamp_ns, 1_000_000_000)
        if not self._check_stream(msg.names, stamp_ns, sequence):
            return
        try:
            update = state.set_joints(msg.names, msg.positions, msg.velocities,
                                      msg.efforts if self.joint_reader.with_efforts else None)
        except NoKnownJointsError as error:
            self.health.note_unknown(error.unknown)
            self._refuse_joint_state(error, receipt_ns)
            return
        except StateError as error:
            self._refuse_joint_state(error, receipt_ns)
            return
        if update.unknown:
            self.health.note_unknown(update.unknown)
        self._repeat_later(msg.names)
        self._took_joints(stamp, stamp_ns)

    def _took_joints(self, stamp: tuple, stamp_ns: int) -> None:
        """Tell the listeners of a joint state taken, then publish (or hold it for the rate)."""
        self.last_joint_stamp_ns = stamp_ns
        for listener in self.listeners:
            listener.on_joints(stamp_ns)
        if self.config.publish_rate > 0:
            self.pending = stamp
        elif self.ready:
            self._publish(stamp)
        elif self.legs_only:
            self._publish_leg_odometry(stamp)

    def _repeat_later(self, names: tuple) -> None:
        """
        Let the next message of this stream, laid out like this one, be taken in one call.

        A taker holds the index maps, the offsets and the stream: it is replaced when its
        stream's layout changes, dropped with the state, the reader or the streams, and with all
        others when a message leaves a joint's velocity unknown (a taker's message would then
        change what is known).
        """
        state, stream = self.state, self._last_stream[1]
        if not state.joint_velocities_complete:
            self._repeats = ()
            return
        layout = self.joint_reader.repeat_layout()
        if any(known is stream and known_layout == layout
               for _, known, known_layout in self._repeats):
            return
        others = tuple(repeat for repeat in self._repeats if repeat[1] is not stream)
        take = None if layout is None else state.repeat_taker(names, layout)
        self._repeats = (others if take is None
                         else ((take, stream, layout), *others[:MAX_REPEATS - 1]))

    @guarded
    def on_wrench(self, frame: str, data: bytes, receipt_ns: Optional[int] = None) -> None:
        """Take a serialized geometry_msgs/WrenchStamped measured at contact `frame`."""
        self.health.wrenches.tick(time.monotonic_ns() if receipt_ns is None else receipt_ns)
        take_wrench = self._take_wrench
        if take_wrench is None:
            return
        try:
            take_wrench(frame, data, self.clock_ns)
        except FrameError as error:
            self._reject('wrench_unknown_frame', f'wrench of contact "{frame}" refused: {error}')
        except StateError as error:
            self._reject(f'wrench_{error.reason}', f'wrench of contact "{frame}" refused: {error}')

    @property
    def legs_only(self) -> bool:
        """
        Tell whether leg odometry alone can be published: the base is unknown, the joints are.

        Only under fixed detection, which needs no base orientation to find the vertical.
        """
        state, estimator = self.state, self.estimator
        return (estimator is not None and estimator.legs_without_base
                and not state.base_known and state.joint_velocities_complete
                and (state.joints_complete or not self.config.require_all_joints))

    def _refuse_joint_state(self, error: StateError, receipt_ns: int) -> None:
        self.last_joint_refusal = (error.reason, receipt_ns)
        self._reject(error.reason, f'joint state refused: {error}')

    def _check_stream(self, names: tuple, stamp_ns: int, sequence: Optional[int]) -> bool:
        """
        Judge a joint state against the last one of its own stream (its name list): take it.

        Publishers of subsets stamp a few ms apart; only a stream's own stamp going backwards is
        time running back (a bag that loops, a simulator reset), and only by more than
        odom_timeout: a message a little older than the last one of its stream came out of
        order (a best-effort transport, a recorder's jitter) and is skipped, counted
        `out_of_order`, since outputs must not go back in time. Sequence gaps are losses.
        """
        last_names, stream = self._last_stream
        if names is not last_names:
            stream = self._streams.get(names)
            if stream is None:
                if len(self._streams) >= MAX_STREAMS:
                    self._streams.clear()
                    self._repeats = ()
                stream = self._streams[names] = _Stream(stamp_ns, sequence)
                self._last_stream = (names, stream)
                return True
            self._last_stream = (names, stream)
        if sequence is not None and stream.sequence is not None and sequence > stream.sequence:
            if sequence > stream.sequence + 1:
                self.health.joint_states.lost(sequence - stream.sequence - 1)
        stream.sequence = sequence
        if stamp_ns < stream.stamp_ns:
            if stream.stamp_ns - stamp_ns <= self.config.odom_timeout * 1e9:
                self.health.events['out_of_order'] += 1
                return False
            self._time_jumped_back(stamp_ns)
        stream.stamp_ns = stamp_ns
        return True

    def _time_jumped_back(self, stamp_ns: int) -> None:
        self.health.events['time_jump_back'] += 1
        self.log.warning('joint state stamp went backwards; waiting for new odometry',
                         throttle_duration_sec=LOG_THROTTLE)
        if self.config.floating_base:
            self.state.forget_base()
            self.odom_stamp_ns = None
        if self.estimator is not None:
            self.estimator.forget()
        for listener in self.listeners:
            listener.on_time_jump(stamp_ns)

    @guarded
    def on_rate_tick(self) -> None:
        """Publish the newest joint state since the last tick (publish_rate > 0)."""
        stamp = self.pending
        if stamp is None:
            return
        if self.ready:
            self.pending = None
            self._publish(stamp)
        elif self.legs_only:
            self.pending = None
            self._publish_leg_odometry(stamp)

    def _publish(self, stamp: tuple) -> None:
        """Send the outputs of the held state; the driver has set the sink's time (Sink.at)."""
        compute = self.compute
        started = compute.start()
        state = self.state
        self.last_update_ns = self.receipt_ns
        estimator, encoder, world_frame = self.estimator, self.encoder, self.world_frame
        k = estimator.kinematics_of(state)
        encoder.send_link_poses(k, stamp, world_frame)
        self.last_result = result = estimator.judge(k, state, stamp, self.receipt_ns)
        encoder.send(result, world_frame, state.base_frame)
        for listener in self.listeners:
            listener.on_update(result)
        compute.add(started)

    def _publish_leg_odometry(self, stamp: tuple) -> None:
        """Send leg odometry alone, from the joints (no base pose or twist known yet)."""
        compute = self.compute
        started = compute.start()
        state = self.state
        self.last_update_ns = self.receipt_ns
        result = self.estimator.update_legs_only(state, stamp, self.receipt_ns)
        self.encoder.send(result, self.world_frame, state.base_frame)
        for listener in self.listeners:
            listener.on_update(result)
        compute.add(started)

    def odometry_age_s(self) -> Optional[float]:
        """Joint-state stamp minus the paired odometry stamp [s]; None when not paired."""
        if self.odom_stamp_ns is None or self.last_joint_stamp_ns is None:
            return None
        return (self.last_joint_stamp_ns - self.odom_stamp_ns) * 1e-9

    def _reject(self, reason: str, text: str) -> None:
        self.health.reject(reason)
        self.log.warning(text, throttle_duration_sec=LOG_THROTTLE)
        for listener in self.listeners:
            listener.on_rejection(reason, text)

    def snapshot(self) -> ProcessorSnapshot:
        """Return what diagnostics and reports read, taken now."""
        state, estimator = self.state, self.estimator
        return ProcessorSnapshot(
            self.model, self.model_problem, self.config, self.health, self.compute,
            len(estimator.kinematics.link_names) if estimator else 0, self._awaiting(),
            state.joints_without_velocity if state is not None else (),
            self.odometry_age_s(), self._refusing(), self.last_update_ns,
            self._contacts_snapshot())

    def _refusing(self) -> Optional[str]:
        """Return why joint states are refused, where the last one was and no update came since."""
        refusal = self.last_joint_refusal
        if refusal is None or (self.last_update_ns is not None
                               and refusal[1] < self.last_update_ns):
            return None
        return refusal[0]

    def _awaiting(self) -> tuple:
        state = self.state
        if state is None:
            return ('robot_description' if self.model is None
                    else 'parameters that fit the model',)
        awaited = []
        missing = state.missing_joints
        if missing and self.config.require_all_joints:
            awaited.append(f'joint_states for {len(missing)} joints: {" ".join(missing)}')
        if not state.base_known:
            awaited.append('odom')
        return tuple(awaited)

    def _contacts_snapshot(self) -> Optional[ContactsSnapshot]:
        estimator, config = self.estimator, self.config
        if estimator is None or not config.contact_frames:
            return None
        stance, states = estimator.stance, tuple(estimator.stance.states.tolist())
        norms = margin = None
        result = self.last_result
        try:
            if result is not None:
                k = result.kinematics
                if k.has_velocity:
                    norms = tuple(np.linalg.norm(
                        k.contact_residual().reshape(len(states), -1), axis=1).tolist())
                margin = (support_of(k.contact_positions(), states).margin(k.com()[:2])
                          if self.model.mass > 0 else NO_MASS)
                if margin is None:
                    margin = 'no contact in contact'
        except StaleKinematicsError:
            pass
        forces = stance.normal_forces
        unknown = tuple((frame, stance.unknown_reason(i, self.state, self.last_joint_stamp_ns))
                        for i, (frame, contact) in enumerate(zip(config.contact_frames, states))
                        if contact == UNKNOWN)
        return ContactsSnapshot(
            config.contact_frames, config.contact_detection.value, stance.measures_forces,
            stance.force_on, stance.force_off, stance.stale_count, estimator.contacts.slips,
            states, None if forces is None else tuple(forces.tolist()), unknown, norms, margin)


def check_fits(model: RobotModel, config: Config) -> None:
    """
    Raise FrameError or ConfigError where the parameters do not fit the model.

    A frame the model lacks is said first; then frames whose topic tokens collide; then
    thresholds that do not fit its mass.
    """
    check_frames(model, config)
    check_tokens(config)
    check_thresholds(model, config)


def check_frames(model: RobotModel, config: Config) -> None:
    """Raise FrameError naming the parameter whose frame the model lacks or cannot use."""
    try:
        model.root_from_frame(config.base_frame or model.root_link, 'base frame')
    except FrameError as error:
        raise FrameError(f'parameter "base_frame": {error}') from None
    for parameter, role in (('links', 'link'), ('contact_frames', 'contact frame'),
                            ('task_frames', 'task frame')):
        for name in getattr(config, parameter):
            try:
                model.frame_id(name, role)
            except FrameError as error:
                raise FrameError(f'parameter "{parameter}": {error}') from None
