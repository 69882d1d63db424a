# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""wbk_node: a thin ROS adapter around the core. Messages -> state -> kinematics -> messages."""

import functools
import time
from typing import Callable, Optional

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PointStamped, PoseArray, Vector3Stamped
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.event_handler import QoSRequestedIncompatibleQoSInfo, SubscriptionEventCallbacks
from rclpy.node import Node
from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    QoSPolicyKind,
    QoSProfile,
    ReliabilityPolicy,
)
from rclpy.qos_overriding_options import QoSOverridingOptions
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray, String

from wbk_ros import conversions, parameters
from wbk_ros.core import ConfigError, FrameError, ModelError, RobotModel, StateError
from wbk_ros.diagnostics_report import DiagnosticsReport
from wbk_ros.health import DurationStats, InputHealth
from wbk_ros.output_pipeline import OutputPipeline
from wbk_ros.serialized_inputs import JointStateReader, MalformedMessageError, OdometryReader

INPUT_DEPTH = 50
"""Inputs queued while a callback runs: 50 ms at 1 kHz; a flood waits behind 50 at most."""
INPUT_QOS = QoSProfile(depth=INPUT_DEPTH, history=HistoryPolicy.KEEP_LAST,
                       reliability=ReliabilityPolicy.RELIABLE)
"""Reliable, as ROS publishers are by default: best effort silently lost 10-90 joint states at a
time in 15 of 26 runs of 11.5 s at 1 kHz, while this machine stalled the node's process."""
INPUT_QOS_OVERRIDES = QoSOverridingOptions.with_default_policies()
"""Declares qos_overrides.<topic>.subscription.{depth,history,reliability} for the inputs: a
robot whose joint states or odometry come best effort sets reliability to best_effort."""
LATCHED_QOS = QoSProfile(depth=1, history=HistoryPolicy.KEEP_LAST,
                         reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
OUTPUT_QOS = QoSProfile(depth=10)
DIAGNOSTICS_PERIOD = 1.0
LOG_THROTTLE = 1.0


def guarded(callback: Callable) -> Callable:
    """Count and log any error of a callback instead of letting it stop the executor."""
    @functools.wraps(callback)
    def run(self, *args):
        try:
            callback(self, *args)
        except Exception as error:  # noqa: B902 - nothing may escape into the executor
            self.health.events['internal_error'] += 1
            self.get_logger().error(f'{callback.__name__} failed: {error!r}',
                                    throttle_duration_sec=LOG_THROTTLE)
    return run


class WbkNode(Node):
    """Subscribes to joint states, odometry and the robot description; publishes kinematics."""

    def __init__(self, **kwargs):
        super().__init__('wbk', **kwargs)
        parameters.declare(self)
        self.config = parameters.read(self)
        self.health = InputHealth()
        self.compute = DurationStats()
        self.model: Optional[RobotModel] = None
        self.pipeline: Optional[OutputPipeline] = None
        self.model_problem = 'awaiting robot_description'
        self.world_frame = self.config.world_frame or 'odom'
        self.odom_stamp_ns: Optional[int] = None
        self.last_joint_stamp_ns: Optional[int] = None
        self.pending_stamp = None
        self._create_publishers()
        self.joint_reader = JointStateReader()
        self.odometry_reader = OdometryReader()
        self._subscribe_input(Odometry, 'odom', self._on_odometry)
        self._subscribe_input(JointState, 'joint_states', self._on_joint_state)
        self._load_model_at_start_up()
        self.add_on_set_parameters_callback(self._check_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)
        self.report = DiagnosticsReport(self)
        self.create_timer(DIAGNOSTICS_PERIOD, self._publish_diagnostics,
                          clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.rate_timer = None
        self._set_rate_timer()

    def _subscribe_input(self, msg_type, topic: str, callback: Callable) -> None:
        """Subscribe to raw CDR bytes, QoS overridable, reporting publishers it cannot take."""
        events = SubscriptionEventCallbacks(
            incompatible_qos=lambda info: self._on_incompatible_qos(topic, info))
        self.create_subscription(msg_type, topic, callback, INPUT_QOS, raw=True,
                                 qos_overriding_options=INPUT_QOS_OVERRIDES,
                                 event_callbacks=events)

    def _on_incompatible_qos(self, topic: str, info: QoSRequestedIncompatibleQoSInfo) -> None:
        self.health.events['incompatible_qos'] += 1
        resolved = self.resolve_topic_name(topic)
        self.get_logger().error(
            f'a publisher on {resolved} offers QoS this subscription cannot take '
            f'({QoSPolicyKind(info.last_policy_kind).name}): nothing arrives from it; for a '
            f'best-effort publisher set qos_overrides.{resolved}.subscription.reliability '
            'to best_effort')

    def _create_publishers(self) -> None:
        self.pub_poses = self.create_publisher(PoseArray, '~/link_poses', OUTPUT_QOS)
        self.pub_names = self.create_publisher(String, '~/link_names', LATCHED_QOS)
        self.pub_residual = self.create_publisher(
            Float64MultiArray, '~/contact_residual', OUTPUT_QOS)
        self.pub_jacobian = self.create_publisher(
            Float64MultiArray, '~/contact_jacobian', OUTPUT_QOS)
        self.pub_com = self.create_publisher(PointStamped, '~/com', OUTPUT_QOS)
        self.pub_com_velocity = self.create_publisher(Vector3Stamped, '~/com_velocity', OUTPUT_QOS)
        self.pub_diagnostics = self.create_publisher(DiagnosticArray, '/diagnostics', OUTPUT_QOS)

    def _load_model_at_start_up(self) -> None:
        """Model from a parameter or file (errors are fatal), else from the latched topic."""
        if self.config.robot_description:
            model = RobotModel.from_xml(self.config.robot_description, self.config.floating_base)
        elif self.config.urdf_path:
            model = RobotModel.from_file(self.config.urdf_path, self.config.floating_base)
        else:
            self.create_subscription(
                String, 'robot_description', self._on_robot_description, LATCHED_QOS)
            return
        self._use_model(model, fatal=True)

    def _use_model(self, model: RobotModel, fatal: bool = False) -> None:
        """Build the outputs for a model; a frame parameter that does not fit it is reported."""
        try:
            pipeline = OutputPipeline(self, model, self.config)
        except FrameError as error:
            if fatal:
                raise
            self.get_logger().error(f'model "{model.name}" does not fit the parameters: {error}')
            self.model, self.model_problem = model, str(error)
            self._replace_pipeline(None)
            return
        self.model, self.model_problem = model, ''
        self._replace_pipeline(pipeline)
        self.pub_names.publish(conversions.link_names_message(pipeline.kinematics.link_names))
        self.get_logger().info(
            f'model "{model.name}": nq={model.nq} nv={model.nv} '
            f'{len(pipeline.kinematics.link_names)} links, '
            f'contacts {list(self.config.contact_frames)}')

    def _replace_pipeline(self, pipeline: Optional[OutputPipeline]) -> None:
        if self.pipeline is not None:
            self.pipeline.destroy()
        self.pipeline = pipeline
        self.last_joint_stamp_ns = self.odom_stamp_ns = None

    @guarded
    def _on_robot_description(self, msg: String) -> None:
        try:
            model = RobotModel.from_xml(msg.data, self.config.floating_base)
        except ModelError as error:
            self.health.events['description_rejected'] += 1
            kept = f'; keeping model "{self.model.name}"' if self.model else ''
            self.get_logger().error(f'robot_description refused: {error}{kept}')
            return
        self._use_model(model)

    @guarded
    def _on_odometry(self, data: bytes) -> None:
        self.health.odometry.tick(time.monotonic_ns())
        pipeline = self.pipeline
        if pipeline is None or not self.config.floating_base:
            return
        try:
            msg = self.odometry_reader.read(data)
        except MalformedMessageError as error:
            self._reject('malformed', f'odometry refused: {error}')
            return
        if msg.child_frame_id != pipeline.state.base_frame:
            self._reject('wrong_child_frame', f'odometry child_frame_id "{msg.child_frame_id}" '
                         f'is not the base frame "{pipeline.state.base_frame}"')
            return
        try:
            pipeline.state.set_base(msg.position, msg.orientation, msg.linear, msg.angular)
        except StateError as error:
            self._reject(error.reason, f'odometry refused: {error}')
            return
        self.odom_stamp_ns = msg.sec * 1_000_000_000 + msg.nanosec
        self.world_frame = self.config.world_frame or msg.frame_id or 'odom'

    @guarded
    def _on_joint_state(self, data: bytes) -> None:
        self.health.joint_states.tick(time.monotonic_ns())
        pipeline = self.pipeline
        if pipeline is None:
            return
        try:
            msg = self.joint_reader.read(data)
        except MalformedMessageError as error:
            self._reject('malformed', f'joint state refused: {error}')
            return
        stamp = (msg.sec, msg.nanosec)
        if stamp == (0, 0):
            self.health.events['zero_stamp'] += 1
            stamp = self.get_clock().now().seconds_nanoseconds()
        try:
            update = pipeline.state.set_joints(msg.names, msg.positions, msg.velocities)
        except StateError as error:
            self._reject(error.reason, f'joint state refused: {error}')
            return
        if update.unknown:
            self.health.note_unknown(update.unknown)
        self._check_time(stamp[0] * 1_000_000_000 + stamp[1], pipeline)
        if self.config.publish_rate > 0:
            self.pending_stamp = stamp
        elif self._ready(pipeline):
            self._publish(pipeline, stamp)

    def _check_time(self, stamp_ns: int, pipeline: OutputPipeline) -> None:
        """Drop the held odometry pairing when the stamp goes backwards (a looping bag)."""
        last = self.last_joint_stamp_ns
        self.last_joint_stamp_ns = stamp_ns
        if last is not None and stamp_ns < last:
            self.health.events['time_jump_back'] += 1
            self.get_logger().warning('joint state stamp went backwards; waiting for new odometry',
                                      throttle_duration_sec=LOG_THROTTLE)
            if self.config.floating_base:
                pipeline.state.base_known = False
                self.odom_stamp_ns = None

    def _ready(self, pipeline: OutputPipeline) -> bool:
        state = pipeline.state
        if self.config.require_all_joints and not state.joints_complete:
            return False
        return state.base_known

    @guarded
    def _on_rate_timer(self) -> None:
        pipeline, stamp = self.pipeline, self.pending_stamp
        if pipeline is not None and stamp is not None and self._ready(pipeline):
            self.pending_stamp = None
            self._publish(pipeline, stamp)

    def _publish(self, pipeline: OutputPipeline, stamp: tuple) -> None:
        started = time.perf_counter()
        pipeline.publish(stamp, self.world_frame, self.config.publish_jacobians)
        self.compute.add(time.perf_counter() - started)

    def odometry_age_s(self) -> Optional[float]:
        """Joint-state stamp minus the paired odometry stamp [s]; None when not paired."""
        if self.odom_stamp_ns is None or self.last_joint_stamp_ns is None:
            return None
        return (self.last_joint_stamp_ns - self.odom_stamp_ns) * 1e-9

    def _reject(self, reason: str, text: str) -> None:
        self.health.reject(reason)
        self.get_logger().warning(text, throttle_duration_sec=LOG_THROTTLE)

    @guarded
    def _publish_diagnostics(self) -> None:
        self.pub_diagnostics.publish(self.report.build(DIAGNOSTICS_PERIOD))

    def _set_rate_timer(self) -> None:
        if self.rate_timer is not None:
            self.destroy_timer(self.rate_timer)
            self.rate_timer = None
        if self.config.publish_rate > 0:
            self.rate_timer = self.create_timer(
                1.0 / self.config.publish_rate, self._on_rate_timer)

    def _check_parameters(self, changed: list) -> SetParametersResult:
        """Refuse bad values, and frame names the current model does not have."""
        overrides = {p.name: p.value for p in changed}
        try:
            config = parameters.read(self, overrides)
            if self.model is not None and not overrides.keys().isdisjoint(
                    ('base_frame', 'links', 'contact_frames')):
                OutputPipeline.check_frames(self.model, config)
            if overrides.get('robot_description'):
                RobotModel.from_xml(overrides['robot_description'], config.floating_base)
        except (ConfigError, FrameError, ModelError) as error:
            return SetParametersResult(successful=False, reason=str(error))
        return SetParametersResult(successful=True)

    def _apply_parameters(self, changed: list) -> None:
        """Rebuild what the change invalidates."""
        self.config = parameters.read(self)
        names = {p.name for p in changed}
        if 'publish_rate' in names:
            self._set_rate_timer()
        if 'robot_description' in names and self.config.robot_description:
            self._use_model(RobotModel.from_xml(self.config.robot_description,
                                                self.config.floating_base))
        elif self.model is not None and not names.isdisjoint(
                ('base_frame', 'links', 'contact_frames', 'contact_model', 'reference_frame')):
            self._use_model(self.model)
