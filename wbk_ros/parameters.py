# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The node's parameters: declarations with descriptors, and validation into a NodeConfig."""

from dataclasses import dataclass
from typing import Any, Optional

from rcl_interfaces.msg import ParameterDescriptor
from rclpy.exceptions import ParameterUninitializedException
from rclpy.node import Node
from rclpy.parameter import Parameter

from wbk_ros.core import ConfigError, ContactModel, parse_contact_model, parse_reference_frame


@dataclass(frozen=True)
class ParameterSpec:
    """One declared parameter."""

    name: str
    default: Any
    description: str
    read_only: bool = False


SPECS = (
    ParameterSpec('robot_description', '', 'URDF XML; "" = urdf_path, else the topic'),
    ParameterSpec('urdf_path', '', 'URDF file read at start-up when robot_description is ""',
                  read_only=True),
    ParameterSpec('floating_base', True, 'free-flyer root fed by odom; false = fixed base',
                  read_only=True),
    ParameterSpec('base_frame', '', 'odometry child frame, fixed to the root; "" = URDF root'),
    ParameterSpec('world_frame', '', 'frame of the outputs; "" = odom header.frame_id, else odom'),
    ParameterSpec('links', Parameter.Type.STRING_ARRAY, 'links published; [] = all links'),
    ParameterSpec('contact_frames', Parameter.Type.STRING_ARRAY, 'frames in rigid contact'),
    ParameterSpec('contact_model', 'point', '"point" (3 rows per contact) or "surface" (6 rows)'),
    ParameterSpec('reference_frame', 'LOCAL_WORLD_ALIGNED',
                  'residual and Jacobian frame: LOCAL_WORLD_ALIGNED, LOCAL or WORLD'),
    ParameterSpec('publish_rate', 0.0, 'output rate [Hz]; 0 = on each joint state'),
    ParameterSpec('odom_timeout', 0.1, 'odometry older than this [s] vs the joint state warns'),
    ParameterSpec('slip_threshold', 0.05, 'contact velocity norm [m/s] above which to WARN'),
    ParameterSpec('publish_jacobians', False, 'also publish the stacked contact Jacobian'),
    ParameterSpec('require_all_joints', True, 'publish only once every movable joint arrived'),
)
NON_NEGATIVE = ('publish_rate', 'odom_timeout', 'slip_threshold')
FRAME_PARAMETERS = ('base_frame', 'links', 'contact_frames')


@dataclass(frozen=True)
class NodeConfig:
    """Validated parameter values."""

    robot_description: str
    urdf_path: str
    floating_base: bool
    base_frame: str
    world_frame: str
    links: tuple
    contact_frames: tuple
    contact_model: ContactModel
    reference_frame: str
    publish_rate: float
    odom_timeout: float
    slip_threshold: float
    publish_jacobians: bool
    require_all_joints: bool


def declare(node: Node) -> None:
    """Declare every parameter with its descriptor."""
    for spec in SPECS:
        node.declare_parameter(spec.name, spec.default, ParameterDescriptor(
            description=spec.description, read_only=spec.read_only))


def check(name: str, value: Any) -> Optional[str]:
    """Why `value` is refused for parameter `name`, or None when it is fine."""
    try:
        if name == 'contact_model':
            parse_contact_model(value)
        elif name == 'reference_frame':
            parse_reference_frame(value)
        elif name in NON_NEGATIVE and not value >= 0.0:
            return f'parameter "{name}" must be >= 0, got {value}'
    except ConfigError as error:
        return f'parameter "{name}": {error}'
    return None


def _value(node: Node, name: str) -> Any:
    """Return a parameter's value; None for a string array declared without one ([])."""
    try:
        return node.get_parameter(name).value
    except ParameterUninitializedException:
        return None


def read(node: Node, overrides: Optional[dict] = None) -> NodeConfig:
    """Read the parameters into a NodeConfig; raise ConfigError naming a bad parameter."""
    values = {spec.name: _value(node, spec.name) for spec in SPECS}
    values.update(overrides or {})
    for name, value in values.items():
        problem = check(name, value)
        if problem:
            raise ConfigError(problem)
    values['links'] = tuple(values['links'] or ())
    values['contact_frames'] = tuple(values['contact_frames'] or ())
    values['contact_model'] = parse_contact_model(values['contact_model'])
    values['publish_rate'] = float(values['publish_rate'])
    values['odom_timeout'] = float(values['odom_timeout'])
    values['slip_threshold'] = float(values['slip_threshold'])
    return NodeConfig(**values)
