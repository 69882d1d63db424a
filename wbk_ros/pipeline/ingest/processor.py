# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
The input rules, outside any rclpy callback: what wbk_node and wbk_bag both apply.

Bytes in (JointState, Odometry, a description), output bytes to a Sink. Stamps, pairing,
readiness, rate gating, rejections and what a parameter change invalidates all live here; the
node only subscribes and wires, the bag tool only reads and writes.
"""

import time
from typing import Callable, Optional

from wbk_ros.core import (
    FrameError,
    NoKnownJointsError,
    RobotModel,
    RobotState,
    StateError,
)
from wbk_ros.estimation.joint_velocity import JointVelocityFilter
from wbk_ros.pipeline.config.parameters import Config
from wbk_ros.pipeline.encode.encoder import OutputEncoder
from wbk_ros.pipeline.encode.outputs import Sink
from wbk_ros.pipeline.estimate.estimator import Estimator
from wbk_ros.pipeline.estimate.imu_base import ImuBase
from wbk_ros.pipeline.estimate.result import UpdateResult
from wbk_ros.pipeline.health.counters import DurationStats, InputHealth
from wbk_ros.pipeline.health.snapshot import ProcessorSnapshot, snapshot_of
from wbk_ros.pipeline.ingest.events import ProcessorListener
from wbk_ros.pipeline.ingest.logs import guarded, Log, LOG_THROTTLE
from wbk_ros.pipeline.ingest.model_life import ModelLife
from wbk_ros.pipeline.ingest.repeats import Repeats
from wbk_ros.pipeline.ingest.streams import JointStreams, Verdict
from wbk_ros.wire.imu import ImuReader
from wbk_ros.wire.inputs import JointStateReader, OdometryReader


class InputProcessor(ModelLife):
    """
    Takes the inputs into the held state and publishes its updates.

    The model, state, estimator and encoder, and what ends each, are ModelLife's. The world
    frame is derived on use, so it follows its parameter at once.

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
        self.odometry_refusal: Optional[str] = None
        """Why the last odometry was refused, where none was taken since."""
        self.pending: Optional[tuple] = None
        """Stamp (sec, nanosec) of the joint state the next rate tick publishes."""
        self.imu_reader = ImuReader()
        self.imu_base: Optional[ImuBase] = None
        """The base filter, under base_source imu."""
        self.velocity_filter: Optional[JointVelocityFilter] = None
        """Joint velocities from positions, unless joint_velocity is measured."""
        self.repeats = Repeats()
        self.streams = JointStreams(self.health.joint_states, self.repeats.forget_joints)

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

    @guarded
    def on_odometry(self, data: bytes, receipt_ns: Optional[int] = None) -> None:
        """Take a serialized nav_msgs/Odometry received at `receipt_ns` (steady clock; now)."""
        self.health.odometry.tick(time.monotonic_ns() if receipt_ns is None else receipt_ns)
        state = self.state
        if state is None or not self.config.floating_base or self.imu_base is not None:
            return
        take = self.repeats.base[0]
        if take is not None:
            stamp_ns = take(data)
            if stamp_ns is not None:
                state.base_known = True
                self._took_base(stamp_ns)
                return
        try:
            msg = self.odometry_reader.read(data)
            if msg.child_frame_id != state.base_frame:
                self._refuse_odometry('wrong_child_frame', f'child_frame_id '
                                      f'"{msg.child_frame_id}", expected base_frame '
                                      f'"{state.base_frame}"')
                return
            state.set_base_values(msg.values, msg.twist_covariance)
        except StateError as error:
            self._refuse_odometry(error.reason, str(error))
            return
        stamp_ns = msg.sec * 1_000_000_000 + msg.nanosec
        if stamp_ns == 0:
            self.health.events['zero_stamp'] += 1
            stamp_ns = self.clock_ns()
        self.odom_frame = msg.frame_id or None
        self.repeats.offer_base(state, self.odometry_reader)
        self._took_base(stamp_ns)

    @guarded
    def on_imu(self, data: bytes, receipt_ns: Optional[int] = None) -> None:
        """Take a serialized sensor_msgs/Imu (base_source imu) received at `receipt_ns`."""
        self.health.imu.tick(time.monotonic_ns() if receipt_ns is None else receipt_ns)
        imu_base, state = self.imu_base, self.state
        if imu_base is None or state is None:
            return
        try:
            msg = self.imu_reader.read(data)
            stamp_ns = msg.sec * 1_000_000_000 + msg.nanosec
            if stamp_ns == 0:
                self.health.events['zero_stamp'] += 1
                stamp_ns = self.clock_ns()
            imu_base.take_imu(msg, stamp_ns, state.base_frame)
        except StateError as error:
            self._reject(f'imu_{error.reason}', f'IMU refused: {error}')
            return
        for listener in self.listeners:
            listener.on_imu(stamp_ns)

    def _refuse_odometry(self, reason: str, cause: str) -> None:
        self.odometry_refusal = f'odometry refused: {cause}'
        self._reject(reason, self.odometry_refusal)

    def _took_base(self, stamp_ns: int) -> None:
        """Pair the base odometry taken with the next joint states; tell the listeners."""
        self.odom_stamp_ns, self.odometry_refusal = stamp_ns, None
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
            for take, stream, _ in self.repeats.joints:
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
        verdict = self.streams.judge(msg.names, stamp_ns, sequence,
                                     self.config.odom_timeout * 1e9)
        if verdict is Verdict.OUT_OF_ORDER:
            self.health.events['out_of_order'] += 1
            return
        if verdict is Verdict.JUMPED_BACK:
            self._time_jumped_back(stamp_ns)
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
        if self._estimates_velocities(msg.velocities):
            velocities = self.velocity_filter
            if velocities.update(state.q, state.v, update.slots, stamp_ns):
                state.velocities_estimated(update.slots)
                state.velocity_variance[velocities.v_indices(update.slots)] = velocities.variance(
                    self.config.joint_position_noise)
            if not state.joint_velocities_complete:
                self.repeats.forget_joints()
        else:
            self.repeats.offer_joints(state, self.joint_reader, msg.names, self.streams.last[1])
        self._took_joints(stamp, stamp_ns)

    def _estimates_velocities(self, velocities) -> bool:
        """Tell whether this message's joint velocities come from the positions' differences."""
        mode = self.config.joint_velocity
        return mode == 'estimated' or (mode == 'auto' and len(velocities) == 0)

    def _took_joints(self, stamp: tuple, stamp_ns: int) -> None:
        """Tell the listeners of a joint state taken, then publish (or hold it for the rate)."""
        self.last_joint_stamp_ns = stamp_ns
        for listener in self.listeners:
            listener.on_joints(stamp_ns)
        if self.imu_base is not None and self.estimator is not None and not self.imu_base.update(
                self.state, stamp_ns, self.estimator.stance.states):
            self.state.forget_base()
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

    def _time_jumped_back(self, stamp_ns: int) -> None:
        self.health.events['time_jump_back'] += 1
        self.log.warning('joint state stamp went backwards; waiting for new odometry',
                         throttle_duration_sec=LOG_THROTTLE)
        if self.config.floating_base:
            self.state.forget_base()
            self.odom_stamp_ns = None
        if self.estimator is not None:
            self.estimator.forget()
        if self.imu_base is not None:
            self.imu_base.restart('the joint state stamp went backwards')
        if self.velocity_filter is not None:
            self.velocity_filter.forget()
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
        self.last_result = result = estimator.judge(
            k, state, stamp, self.receipt_ns,
            None if self.imu_base is None else self.imu_base.last)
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
        return snapshot_of(self)
