# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""WbkNode: subscribes raw bytes into the input processor; its outputs go to rclpy publishers."""

import functools
import time
from typing import Callable

from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.event_handler import QoSRequestedIncompatibleQoSInfo, SubscriptionEventCallbacks
from rclpy.node import Node
from rclpy.qos import QoSPolicyKind
from sensor_msgs.msg import Imu, JointState
from std_msgs.msg import String

from wbk_ros.core import ConfigError, ContactDetection, FrameError, ModelError
from wbk_ros.node import parameters
from wbk_ros.node.publisher_sink import PublisherSink
from wbk_ros.node.qos import INPUT_QOS, INPUT_QOS_OVERRIDES, LATCHED_QOS
from wbk_ros.pipeline.config.fits import fit_problems
from wbk_ros.pipeline.config.model_source import description_model, model_of
from wbk_ros.pipeline.config.parameters import (
    Config, config_from_values, config_values, fits_model, Rebuilds, rebuilt_by, SPEC)
from wbk_ros.pipeline.encode import outputs
from wbk_ros.pipeline.encode.topic_names import wrench_topic
from wbk_ros.pipeline.health.diagnostics import diagnostics_message, take_snapshot
from wbk_ros.pipeline.ingest.logs import guarded
from wbk_ros.pipeline.ingest.processor import InputProcessor
from wbk_ros.wire.diagnostic_cdr import diagnostic_array_cdr

DIAGNOSTICS_PERIOD = 1.0


class WbkNode(Node):
    """Subscribes to joint states, odometry and the robot description; publishes kinematics."""

    def __init__(self, message_info: bool = False, **kwargs):
        """
        Create the node; `message_info` takes each joint state's sequence number to count losses.

        rclpy 7.1's EventsExecutor cannot hand a raw subscription its message info (it fails
        with "null argument to internal routine"); it also keeps up, so it needs none.
        """
        super().__init__('wbk', **kwargs)
        self.log = self.get_logger()
        self._accepted_model = None
        """A description the parameter check built, applied after the change."""
        self._undoing = False
        """A failed change is being undone: its stored values are set back, nothing applied."""
        config = parameters.declare(self)
        self.sink = PublisherSink(self)
        self.processor = InputProcessor(config, self.sink, self._now_ns, self.log)
        self._send_diagnostics = self.sink.add(outputs.DIAGNOSTICS)
        self._subscribe_input(Odometry, 'odom', self.processor.on_odometry)
        self._subscribe_input(JointState, 'joint_states', self._on_joint_state_with_info
                              if message_info else self.processor.on_joint_state)
        self._wrench_subscriptions: dict = {}
        """Contact frame -> its wrench subscription, under wrench detection."""
        self._subscribe_wrenches()
        self._imu_subscription = None
        self._subscribe_imu()
        self._load_model_at_start_up()
        self.add_pre_set_parameters_callback(self._normalize_parameters)
        self.add_on_set_parameters_callback(self._check_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)
        self.create_timer(DIAGNOSTICS_PERIOD, self._publish_diagnostics,
                          clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.rate_timer = None
        self._set_rate_timer()

    @property
    def config(self):
        """Return the validated parameters in force."""
        return self.processor.config

    @property
    def health(self):
        """Counters of what arrived and what was refused."""
        return self.processor.health

    @property
    def model(self):
        """Return the robot model in use, None before one arrives."""
        return self.processor.model

    def _now_ns(self) -> int:
        return self.get_clock().now().nanoseconds

    def _subscribe_input(self, msg_type, topic: str, callback: Callable):
        """Subscribe to raw CDR bytes, QoS overridable, reporting publishers it cannot take."""
        events = SubscriptionEventCallbacks(
            incompatible_qos=lambda info: self._on_incompatible_qos(topic, info))
        return self.create_subscription(msg_type, topic, callback, INPUT_QOS, raw=True,
                                        qos_overriding_options=INPUT_QOS_OVERRIDES,
                                        event_callbacks=events)

    def _subscribe_wrenches(self) -> None:
        """Subscribe `contacts/<token>/wrench` of each contact frame under wrench detection."""
        config = self.config
        wanted = (set(config.contact_frames)
                  if config.contact_detection is ContactDetection.WRENCH else set())
        for frame in set(self._wrench_subscriptions) - wanted:
            self.destroy_subscription(self._wrench_subscriptions.pop(frame))
        for frame in sorted(wanted - set(self._wrench_subscriptions)):
            self._wrench_subscriptions[frame] = self._subscribe_input(
                WrenchStamped, wrench_topic(frame),
                functools.partial(self.processor.on_wrench, frame))

    def _subscribe_imu(self) -> None:
        """Subscribe `imu` under base_source imu, and only then."""
        wanted = self.config.base_source == 'imu'
        if wanted and self._imu_subscription is None:
            self._imu_subscription = self._subscribe_input(Imu, 'imu', self.processor.on_imu)
        elif not wanted and self._imu_subscription is not None:
            self.destroy_subscription(self._imu_subscription)
            self._imu_subscription = None

    def _on_joint_state_with_info(self, data: bytes, info: dict) -> None:
        self.processor.on_joint_state(data, time.monotonic_ns(),
                                      info['publication_sequence_number'])

    @guarded
    def _on_incompatible_qos(self, topic: str, info: QoSRequestedIncompatibleQoSInfo) -> None:
        self.health.events['incompatible_qos'] += 1
        resolved = self.resolve_topic_name(topic)
        self.get_logger().error(
            f'a publisher on {resolved} offers QoS this subscription cannot take '
            f'({QoSPolicyKind(info.last_policy_kind).name}): nothing arrives from it; for a '
            f'best-effort publisher set qos_overrides.{resolved}.subscription.reliability '
            'to best_effort')

    def _load_model_at_start_up(self) -> None:
        """Model from a parameter or file (errors are fatal), else from the latched topic."""
        model = model_of(self.config)
        if model is None:
            self.create_subscription(String, 'robot_description', self._on_robot_description,
                                     LATCHED_QOS)
            return
        self.processor.use_model(model)

    @guarded
    def _on_robot_description(self, msg: String) -> None:
        self.processor.on_description(msg.data)

    @guarded
    def _publish_diagnostics(self) -> None:
        snapshot = take_snapshot(self.processor, DIAGNOSTICS_PERIOD)
        stamp = self.get_clock().now().to_msg()
        self._send_diagnostics(diagnostic_array_cdr(
            diagnostics_message(snapshot, self.get_fully_qualified_name(), stamp)))

    def _set_rate_timer(self) -> None:
        if self.rate_timer is not None:
            self.destroy_timer(self.rate_timer)
            self.rate_timer = None
        if self.config.publish_rate > 0:
            self.rate_timer = self.create_timer(1.0 / self.config.publish_rate,
                                                self.processor.on_rate_tick)

    def _normalize_parameters(self, changed: list) -> list:
        """Store accepted values in their declared types (50 as 50.0, [] as a string array)."""
        return [parameters.normalized(parameter) for parameter in changed]

    def _check_parameters(self, changed: list) -> SetParametersResult:
        """
        Refuse bad values, frames the model lacks, and a description that does not fit.

        Only the node's own parameters are judged: rclpy's (`qos_overrides.*`, declared with a
        subscription; `use_sim_time`) pass as rclpy set them. Nothing raised here ends the node.
        """
        changed = [p for p in changed if p.name in SPEC]
        if not changed:
            return SetParametersResult(successful=True)
        try:
            return self._judge_parameters(changed)
        except Exception as error:  # noqa: B902 - a parameter callback must never end the node
            self.health.events['internal_error'] += 1
            self.log.error(f'checking parameters failed: {error!r}')
            return SetParametersResult(successful=False, reason=f'internal error: {error}')

    def _judge_parameters(self, changed: list) -> SetParametersResult:
        proposed = parameters.values(self)
        proposed.update({p.name: p.value for p in changed})
        names = {p.name for p in changed}
        new_description = ('robot_description' in names and proposed['robot_description']
                           and proposed['robot_description'] != self.processor.description)
        try:
            config = config_from_values(proposed)
            model = self.model
            if new_description:
                try:
                    model = description_model(config.robot_description, config)
                except ModelError as error:
                    self.processor.refuse_description(str(error))
                    raise
            if model is not None and fits_model(names):
                problems = self._problems(model, config, names, new_description)
                if problems:
                    if new_description:
                        self.processor.refuse_description(f'model "{model.name}": {problems}')
                    raise ConfigError(problems)
        except (ConfigError, FrameError, ModelError) as error:
            return SetParametersResult(successful=False, reason=str(error))
        self._accepted_model = model if new_description else None
        return SetParametersResult(successful=True)

    def _problems(self, model, config: Config, names: set, new_model: bool) -> str:
        """
        Say why the change does not fit the model ('' where it does).

        Where the parameters in force fit the model, every parameter must still fit; where they
        do not (a new robot on the topic), each changed one is judged on its own, so the model
        can be reached one `ros2 param set` at a time.
        """
        problems = fit_problems(model, config)
        if not new_model and self.processor.state is None:
            problems = {name: why for name, why in problems.items() if name in names}
        return '; '.join(problems.values())

    @guarded
    def _apply_parameters(self, changed: list) -> None:
        """Rebuild what the change invalidates, or, where that fails, undo the change whole."""
        names = {p.name for p in changed if p.name in SPEC}
        if not names or self._undoing:
            return
        before = self.processor.config
        try:
            self._apply(config_from_values(parameters.values(self)), names)
        except Exception as error:  # noqa: B902 - a failed change is undone, the node goes on
            self.health.events['internal_error'] += 1
            self.log.error(f'applying {", ".join(sorted(names))} failed, undone: {error!r}')
            self._undo(before, names)

    def _apply(self, config: Config, names: set) -> None:
        model, self._accepted_model = self._accepted_model, None
        if model is not None:
            self.processor.config = config
            self.processor.use_model(model, config.robot_description)
        else:
            self.processor.reconfigure(config, names)
        rebuilds = rebuilt_by(names)
        if Rebuilds.RATE_TIMER in rebuilds:
            self._set_rate_timer()
        if Rebuilds.WRENCH_INPUTS in rebuilds:
            self._subscribe_wrenches()
        if Rebuilds.IMU_INPUT in rebuilds:
            self._subscribe_imu()

    def _undo(self, before: Config, names: set) -> None:
        """Put the parameters in force before a change back: processor, stored values, inputs."""
        self.processor.config = before
        values = config_values(before)
        self._undoing = True
        try:
            self.set_parameters([parameters.typed(name, values[name]) for name in sorted(names)])
        finally:
            self._undoing = False
        self._set_rate_timer()
        self._subscribe_wrenches()
        self._subscribe_imu()
