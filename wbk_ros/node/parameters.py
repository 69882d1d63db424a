# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
The node's parameters in rclpy: declared from the specs, read into a Config, normalized.

Each is declared with dynamic typing so that what the `ros2` command line sends reaches the
validation, which accepts an integer for a double and an empty list of any element type for a
string list, and refuses anything else in one line naming the parameter and its type. Accepted
values are stored in the declared type (50 as 50.0, `[]` as an empty string array).
"""

from typing import Any

from rcl_interfaces.msg import ParameterDescriptor
from rclpy.node import Node
from rclpy.parameter import Parameter

from wbk_ros.core import ConfigError
from wbk_ros.pipeline.config.parameters import (
    coerce, Config, config_from_values, Kind, SPEC, SPECS)

PARAMETER_TYPE = {Kind.STRING: Parameter.Type.STRING, Kind.BOOL: Parameter.Type.BOOL,
                  Kind.DOUBLE: Parameter.Type.DOUBLE,
                  Kind.STRING_LIST: Parameter.Type.STRING_ARRAY}


def declare(node: Node) -> Config:
    """Declare every parameter with its descriptor; return the validated start-up Config."""
    for spec in SPECS:
        default = list(spec.default) if spec.kind is Kind.STRING_LIST else spec.default
        node.declare_parameter(spec.name, default, ParameterDescriptor(
            description=spec.description, read_only=spec.read_only, dynamic_typing=True))
    config = config_from_values(values(node))
    retyped = [normalized(parameter) for parameter in node.get_parameters(list(SPEC))]
    node.set_parameters([parameter for parameter, old in zip(
        retyped, node.get_parameters(list(SPEC))) if parameter.type_ != old.type_
        and not SPEC[parameter.name].read_only])
    return config


def values(node: Node) -> dict:
    """Return every parameter's current value, by name."""
    return {parameter.name: parameter.value for parameter in node.get_parameters(list(SPEC))}


def typed(name: str, value: Any) -> Parameter:
    """Return a parameter of the node in its declared type."""
    kind = SPEC[name].kind
    return Parameter(name, PARAMETER_TYPE[kind],
                     list(value) if kind is Kind.STRING_LIST else value)


def normalized(parameter: Parameter) -> Parameter:
    """Return the parameter in its declared type; itself when unfit (validation says why)."""
    if parameter.name not in SPEC:
        return parameter
    try:
        value: Any = coerce(parameter.name, parameter.value)
    except ConfigError:
        return parameter
    return typed(parameter.name, value)
