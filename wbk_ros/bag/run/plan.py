# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
What a run reads, settled before anything is written: parameters, input topics, the model.

Every refusal is a `Refused` whose text is the one line the user sees.
"""

from typing import Optional

from wbk_ros.bag.output.sink import resolve
from wbk_ros.bag.run import parameters
from wbk_ros.bag.run.settings import RunSettings
from wbk_ros.core import ConfigError, ContactDetection, ModelError, RobotModel
from wbk_ros.pipeline.config.model_source import model_of
from wbk_ros.pipeline.config.parameters import Config, config_from_values
from wbk_ros.pipeline.encode.topic_names import topic_token, wrench_topic

INPUT_TYPES = {'joint_states': 'sensor_msgs/msg/JointState', 'odom': 'nav_msgs/msg/Odometry',
               'imu': 'sensor_msgs/msg/Imu', 'robot_description': 'std_msgs/msg/String'}
WRENCH_TYPE = 'geometry_msgs/msg/WrenchStamped'


class Refused(Exception):
    """The run cannot start; the text says why in one line."""


def parameter_values(options: RunSettings) -> tuple:
    """
    Read the node's parameters from params files, then -p, then --urdf; and what was ignored.

    rclpy's own parameters (`use_sim_time`, `qos_overrides.*`) are accepted and said once:
    offline they mean nothing.
    """
    values = {}
    try:
        for path in options.params_file:
            values.update(parameters.from_params_file(path, options.namespace))
        values.update(parameters.from_assignments(options.assignments))
    except ConfigError as error:
        raise Refused(str(error)) from None
    if options.urdf is not None:
        values['urdf_path'] = str(options.urdf)
    ignored = sorted(name for name in values if parameters.is_rclpy_parameter(name))
    for name in ignored:
        del values[name]
    notes = ((f'{", ".join(ignored)}: no meaning offline, ignored',) if ignored else ())
    return values, notes


def wrench_topic_of(options: RunSettings, frame: str) -> str:
    """Return the wrench topic read for a contact frame: <ns>/contacts/, or --wrench-prefix."""
    if options.wrench_prefix:
        return f'{options.wrench_prefix.rstrip("/")}/{topic_token(frame)}/wrench'
    return resolve(wrench_topic(frame), options.namespace, 'wbk')


def all_wrenches_recorded(options: RunSettings, config: Config, available: dict) -> bool:
    """Tell whether the bag has a WrenchStamped topic for every contact frame."""
    return bool(config.contact_frames) and all(
        available.get(wrench_topic_of(options, frame)) == WRENCH_TYPE
        for frame in config.contact_frames)


def wrench_fallback(options: RunSettings, config: Config, available: dict) -> tuple:
    """Say why detection stays `fixed` where the bag holds wrenches elsewhere: (note,) or ()."""
    elsewhere = sorted(topic for topic, kind in available.items() if kind == WRENCH_TYPE)
    if not config.contact_frames or not elsewhere:
        return ()
    expected = ', '.join(wrench_topic_of(options, frame) for frame in config.contact_frames)
    return (f'contact_detection: fixed, though the bag has WrenchStamped topics '
            f'{", ".join(elsewhere)} (not {expected}: --wrench-prefix names where they are)',)


def config_of(values: dict) -> Config:
    """Validate the parameter values; Refused with the reason where they are unfit."""
    try:
        return config_from_values(values)
    except ConfigError as error:
        raise Refused(str(error)) from None


def topic_names(options: RunSettings) -> dict:
    """Return the topic each input is read from: the option naming it, else <ns>/<input>."""
    namespace = options.namespace
    return {'joint_states': options.joint_states or resolve('joint_states', namespace, 'wbk'),
            'odom': options.odom or resolve('odom', namespace, 'wbk'),
            'imu': options.imu or resolve('imu', namespace, 'wbk'),
            'robot_description': resolve('robot_description', namespace, 'wbk')}


def imu_base_by_itself(options: RunSettings, values: dict, available: dict) -> tuple:
    """
    Return (values, notes): base_source imu where a floating base has no odometry but an IMU.

    As with wrenches, only where base_source is not set: the bag holds no odometry topic and
    holds an Imu topic.
    """
    if 'base_source' in values or not config_of(values).floating_base:
        return values, ()
    topics = topic_names(options)
    if topics['odom'] in available or available.get(topics['imu']) != INPUT_TYPES['imu']:
        return values, ()
    return {**values, 'base_source': 'imu'}, (
        f'base_source: imu (the bag has {topics["imu"]} and no {topics["odom"]}: the base is '
        'estimated from the IMU and the stance legs)',)


def input_topics(options: RunSettings, config: Config, available: dict) -> dict:
    """Return the topics read for each input, checked against what the bag has."""
    topics = topic_names(options)
    listing = ', '.join(f'{topic} ({kind})' for topic, kind in sorted(available.items()))
    base = 'imu' if config.base_source == 'imu' else 'odom'
    needed = ['joint_states'] + ([base] if config.floating_base else [])
    if base == 'imu':
        del topics['odom']
    else:
        del topics['imu']
    for role in needed:
        if topics[role] not in available:
            raise Refused(f'the bag has no {role} topic "{topics[role]}"; it has: '
                          f'{listing or "no topics"}')
    for role, topic in topics.items():
        if topic in available and available[topic] != INPUT_TYPES[role]:
            raise Refused(f'topic "{topic}" holds {available[topic]}, which wbk_bag cannot read '
                          f'as {role} ({INPUT_TYPES[role]})')
    return topics


def wrench_topics(options: RunSettings, config: Config, available: dict) -> tuple:
    """Return ({topic: contact frame} of the wrenches read, the wrench topics the bag lacks)."""
    if config.contact_detection is not ContactDetection.WRENCH:
        return {}, []
    topics = {wrench_topic_of(options, frame): frame for frame in config.contact_frames}
    for topic in topics:
        if topic in available and available[topic] != WRENCH_TYPE:
            raise Refused(f'topic "{topic}" holds {available[topic]}, which wbk_bag cannot read '
                          f'as a contact wrench ({WRENCH_TYPE})')
    missing = [topic for topic in topics if topic not in available]
    return {topic: frame for topic, frame in topics.items() if topic in available}, missing


def start_model(config: Config, topics: dict, available: dict) -> Optional[RobotModel]:
    """Build the model the parameters give; None when the bag's robot_description will."""
    try:
        model = model_of(config)
    except ModelError as error:
        raise Refused(str(error)) from None
    if model is not None:
        return model
    if topics['robot_description'] not in available:
        raise Refused(f'no URDF: give --urdf, -p urdf_path:=FILE or -p robot_description:=XML, '
                      f'or record {topics["robot_description"]} in the bag')
    return None
