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

from wbk_ros.core import (
    ContactDetection,
    FrameError,
    ModelError,
    NoKnownJointsError,
    RobotModel,
    RobotState,
    StateError,
    WholeBodyKinematics,
)
from wbk_ros.pipeline.config import Config
from wbk_ros.pipeline.contacts import ContactTracker
from wbk_ros.pipeline.encoder import OutputEncoder
from wbk_ros.pipeline.health import DurationStats, InputHealth
from wbk_ros.pipeline.outputs import Sink
from wbk_ros.wire.inputs import JointStateReader, OdometryReader

LOG_THROTTLE = 1.0
KINEMATICS_PARAMETERS = frozenset((
    'links', 'contact_frames', 'contact_model', 'reference_frame', 'publish_jacobians',
    'contact_detection', 'contact_force_on', 'contact_force_off', 'publish_leg_odometry',
    'slip_threshold', 'odom_timeout', 'task_frames', 'publish_drift', 'publish_momentum',
    'markers_rate'))
"""Parameters whose change rebuilds the kinematics, contacts and outputs (the state stays)."""
MAX_STREAMS = 32
"""Joint-state streams (distinct name lists) whose stamps are remembered."""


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
    Holds model, state, kinematics and outputs, each with what invalidates it.

    The model lives until a new description; the state (joint values, base) with the model, its
    base until `base_frame` changes; kinematics and encoder until a kinematics parameter changes.
    The world frame is derived on use, so it follows its parameter at once.
    """

    def __init__(self, config: Config, sink: Sink, clock_ns: Callable[[], int], log: Log):
        self.config = config
        self.sink = sink
        self.clock_ns = clock_ns
        """The clock a zero stamp is replaced with (the node's clock; the bag's log time)."""
        self.log = log
        self.health = InputHealth()
        self.compute = DurationStats()
        self.model: Optional[RobotModel] = None
        self.model_problem = 'robot_description'
        """Why nothing is published ('' once model and parameters fit)."""
        self.state: Optional[RobotState] = None
        self.encoder: Optional[OutputEncoder] = None
        self.joint_reader = JointStateReader()
        self.odometry_reader = OdometryReader()
        self.odom_frame: Optional[str] = None
        self.odom_stamp_ns: Optional[int] = None
        self.last_joint_stamp_ns: Optional[int] = None
        self.receipt_ns = 0
        """Steady-clock (or log) time of the last joint state: what caps the markers' rate."""
        self.last_kinematics = None
        """The Kinematics of the last update, valid until the next (the report reads it)."""
        self.pending: Optional[tuple] = None
        """Stamp (sec, nanosec) of the joint state the next rate tick publishes."""
        self._streams: dict = {}
        self._last_stream: tuple = (None, None)
        """(names, stream) of the last joint state: a reader hands the same tuple again."""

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
        """Take a new model: new state and outputs; FrameError if the parameters do not fit."""
        if self.encoder is not None:
            self.encoder.retire()
        self.model, self.state, self.encoder = model, None, None
        self.last_joint_stamp_ns = self.odom_stamp_ns = None
        self.pending = None
        self._streams, self._last_stream = {}, (None, None)
        try:
            check_frames(model, self.config)
        except FrameError as error:
            self.model_problem = str(error)
            raise
        self.state = RobotState(model, self.config.base_frame or None)
        self._build_outputs()
        self.log.info(f'model "{model.name}": nq={model.nq} nv={model.nv} '
                      f'{len(self.encoder.kinematics.link_names)} links, '
                      f'contacts {list(self.config.contact_frames)}')

    def reconfigure(self, config: Config, changed: set) -> None:
        """Apply new parameters, rebuilding only what the changed ones invalidate."""
        self.config = config
        if self.model is None:
            return
        if self.state is None:
            try:
                self.use_model(self.model)
            except FrameError as error:
                self.log.error(f'model "{self.model.name}" does not fit the parameters: {error}')
            return
        if 'base_frame' in changed:
            self.state.rebase(config.base_frame or None)
            self.odom_stamp_ns = None
        if not KINEMATICS_PARAMETERS.isdisjoint(changed):
            self._build_outputs()

    def _build_outputs(self) -> None:
        config, old = self.config, self.encoder
        kinematics = WholeBodyKinematics(
            self.model, config.links or None, config.contact_frames, config.contact_model,
            config.reference_frame, config.task_frames,
            config.publish_drift or config.publish_momentum)
        contacts = ContactTracker(self.model, config, config.publish_leg_odometry)
        self.encoder = OutputEncoder(kinematics, self.sink, config, contacts)
        self.joint_reader.with_efforts = contacts.detection is ContactDetection.EFFORT
        if old is not None:
            old.retire(keep=self.encoder.own_outputs)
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
        except FrameError as error:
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
        try:
            msg = self.odometry_reader.read(data)
            if msg.child_frame_id != state.base_frame:
                self._reject('wrong_child_frame', f'odometry child_frame_id '
                             f'"{msg.child_frame_id}" is not the base frame "{state.base_frame}"')
                return
            state.set_base(msg.position, msg.orientation, msg.linear, msg.angular)
        except StateError as error:
            self._reject(error.reason, f'odometry refused: {error}')
            return
        stamp_ns = msg.sec * 1_000_000_000 + msg.nanosec
        if stamp_ns == 0:
            self.health.events['zero_stamp'] += 1
            stamp_ns = self.clock_ns()
        self.odom_stamp_ns = stamp_ns
        self.odom_frame = msg.frame_id or None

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
        try:
            msg = self.joint_reader.read(data)
            update = state.set_joints(msg.names, msg.positions, msg.velocities,
                                      msg.efforts if self.joint_reader.with_efforts else None)
        except NoKnownJointsError as error:
            self.health.note_unknown(error.unknown)
            self._reject(error.reason, f'joint state refused: {error}')
            return
        except StateError as error:
            self._reject(error.reason, f'joint state refused: {error}')
            return
        if update.unknown:
            self.health.note_unknown(update.unknown)
        stamp = (msg.sec, msg.nanosec)
        stamp_ns = msg.sec * 1_000_000_000 + msg.nanosec
        if stamp_ns == 0:
            self.health.events['zero_stamp'] += 1
            stamp_ns = self.clock_ns()
            stamp = divmod(stamp_ns, 1_000_000_000)
        self._check_stream(msg.names, stamp_ns, sequence)
        self.last_joint_stamp_ns = stamp_ns
        if self.config.publish_rate > 0:
            self.pending = stamp
        elif self.ready:
            self._publish(stamp)
        elif self.legs_only:
            self._publish_leg_odometry(stamp)

    @guarded
    def on_wrench(self, frame: str, data: bytes, receipt_ns: Optional[int] = None) -> None:
        """Take a serialized geometry_msgs/WrenchStamped measured at contact `frame`."""
        self.health.wrenches.tick(time.monotonic_ns() if receipt_ns is None else receipt_ns)
        encoder = self.encoder
        if encoder is None or encoder.contacts.detection is not ContactDetection.WRENCH:
            return
        try:
            encoder.contacts.take_wrench(frame, data, self.clock_ns)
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
        state, encoder = self.state, self.encoder
        return (encoder is not None and encoder.contacts.with_leg_odometry
                and encoder.contacts.detection is ContactDetection.FIXED
                and not state.base_known and state.joint_velocities_complete
                and (state.joints_complete or not self.config.require_all_joints))

    def _check_stream(self, names: tuple, stamp_ns: int, sequence: Optional[int]) -> None:
        """
        Judge a joint state against the last one of its own stream (its name list).

        Publishers of subsets stamp a few ms apart; only a stream's own stamp going backwards is
        time running back (a bag that loops, a simulator reset). Sequence gaps are losses.
        """
        last_names, stream = self._last_stream
        if names is not last_names:
            stream = self._streams.get(names)
            if stream is None:
                if len(self._streams) >= MAX_STREAMS:
                    self._streams.clear()
                stream = self._streams[names] = _Stream(stamp_ns, sequence)
                self._last_stream = (names, stream)
                return
            self._last_stream = (names, stream)
        if sequence is not None and stream.sequence is not None and sequence > stream.sequence:
            if sequence > stream.sequence + 1:
                self.health.joint_states.lost(sequence - stream.sequence - 1)
        stream.sequence = sequence
        if stamp_ns < stream.stamp_ns:
            self._time_jumped_back()
        stream.stamp_ns = stamp_ns

    def _time_jumped_back(self) -> None:
        self.health.events['time_jump_back'] += 1
        self.log.warning('joint state stamp went backwards; waiting for new odometry',
                         throttle_duration_sec=LOG_THROTTLE)
        if self.config.floating_base:
            self.state.forget_base()
            self.odom_stamp_ns = None
        if self.encoder is not None:
            self.encoder.contacts.forget()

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
        started = time.perf_counter()
        state, encoder = self.state, self.encoder
        k = encoder.kinematics.update(state.q, state.v if state.has_velocity else None)
        encoder.contacts.update(k, state, stamp[0] * 1_000_000_000 + stamp[1])
        encoder.send_update(k, stamp, self.world_frame, self.receipt_ns)
        self.last_kinematics = k
        if encoder.contacts.with_leg_odometry:
            encoder.send_leg_odometry(stamp, state.base_frame)
        self.compute.add(time.perf_counter() - started)

    def _publish_leg_odometry(self, stamp: tuple) -> None:
        """Send leg odometry alone, from the joints (no base pose or twist known yet)."""
        started = time.perf_counter()
        state, encoder = self.state, self.encoder
        k = encoder.kinematics.update(state.q, None)
        encoder.contacts.update_leg_odometry(k, state)
        encoder.send_leg_odometry(stamp, state.base_frame)
        self.compute.add(time.perf_counter() - started)

    def odometry_age_s(self) -> Optional[float]:
        """Joint-state stamp minus the paired odometry stamp [s]; None when not paired."""
        if self.odom_stamp_ns is None or self.last_joint_stamp_ns is None:
            return None
        return (self.last_joint_stamp_ns - self.odom_stamp_ns) * 1e-9

    def _reject(self, reason: str, text: str) -> None:
        self.health.reject(reason)
        self.log.warning(text, throttle_duration_sec=LOG_THROTTLE)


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
