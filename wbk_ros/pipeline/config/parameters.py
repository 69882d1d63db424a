# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The node's parameters as data: specs, coercion of what ROS tools send, and validation."""

from array import array
from dataclasses import dataclass
import enum
import math
from typing import Any, Mapping, NamedTuple, Optional

from wbk_ros.core import (
    ConfigError,
    ContactDetection,
    ContactModel,
    parse_contact_detection,
    parse_contact_model,
)
from wbk_ros.pipeline.encode.topic_names import topic_token


class Kind(enum.Enum):
    """The type a parameter holds, as its refusals name it."""

    STRING = 'string'
    BOOL = 'bool'
    DOUBLE = 'double'
    STRING_LIST = 'string list'


class Rebuilds(enum.Flag):
    """What a change of a parameter invalidates, so what applying it rebuilds."""

    NOTHING = 0
    MODEL = enum.auto()
    """The model, and with it everything (robot_description)."""
    BASE = enum.auto()
    """The base the odometry sets (its frame)."""
    OUTPUTS = enum.auto()
    """Kinematics, stance, contacts and outputs; the held state stays."""
    RATE_TIMER = enum.auto()
    """The node's publish_rate timer."""
    WRENCH_INPUTS = enum.auto()
    """The node's wrench subscriptions."""
    BASE_FILTER = enum.auto()
    """The filter that estimates the base from the IMU (it starts again)."""
    IMU_INPUT = enum.auto()
    """The node's IMU subscription."""


class Quantity(NamedTuple):
    """What a double parameter measures: its name and unit in refusals, its largest value."""

    name: str
    unit: str
    maximum: float = math.inf

    def refusal(self, parameter: str, value: float) -> Optional[str]:
        """Return why `value` cannot be used as this quantity, or None."""
        if math.isfinite(value) and 0.0 <= value <= self.maximum:
            return None
        if math.isfinite(self.maximum):
            return (f'parameter "{parameter}" must be a {self.name} {self.unit} from 0 to '
                    f'{self.maximum:g}, got {value:g}')
        return (f'parameter "{parameter}" must be a finite {self.name} {self.unit} >= 0, '
                f'got {value:g}')


MAX_RATE = 1000.0
"""The highest rate [Hz] a rate parameter takes: an rclpy timer's or a throttle's, at most that
of the joint states it follows."""
DURATION, SPEED, FORCE = Quantity('duration', '[s]'), Quantity('speed', '[m/s]'), Quantity(
    'force', '[N]')
RATE = Quantity('rate', '[Hz]', MAX_RATE)
CUTOFF = Quantity('cutoff frequency', '[Hz]', MAX_RATE)


def noise(unit: str) -> Quantity:
    """Return the quantity of a noise parameter in `unit`."""
    return Quantity('noise', unit)


@dataclass(frozen=True)
class ParameterSpec:
    """One parameter: its type, default, description, and what a change of it touches."""

    name: str
    kind: Kind
    default: Any
    description: str
    read_only: bool = False
    rebuilds: Rebuilds = Rebuilds.NOTHING
    fits_model: bool = False
    """Checked against the model: the frames it names, or the mass its thresholds need."""
    quantity: Optional[Quantity] = None
    """What a double measures: it must be finite, >= 0 and within its maximum."""
    choices: tuple = ()
    """An enum's values in their documented spelling; any case is taken and stored so."""
    frame_id: bool = False
    """A frame id as tf2 takes it: no leading "/", no white space."""


SPECS = (
    ParameterSpec('robot_description', Kind.STRING, '',
                  'URDF XML; "" = urdf_path, else the robot_description topic',
                  rebuilds=Rebuilds.MODEL, fits_model=True),
    ParameterSpec('urdf_path', Kind.STRING, '',
                  'URDF file read at start-up when robot_description is ""', read_only=True),
    ParameterSpec('floating_base', Kind.BOOL, True,
                  'free-flyer root fed by odom; false = fixed base', read_only=True),
    ParameterSpec('base_frame', Kind.STRING, '',
                  'odometry child frame, fixed to the root; "" = URDF root',
                  rebuilds=Rebuilds.BASE, fits_model=True, frame_id=True),
    ParameterSpec('world_frame', Kind.STRING, '',
                  'frame of the outputs; "" = odom header.frame_id, else odom', frame_id=True),
    ParameterSpec('links', Kind.STRING_LIST, (), 'links published; [] = all links',
                  rebuilds=Rebuilds.OUTPUTS, fits_model=True),
    ParameterSpec('contact_frames', Kind.STRING_LIST, (), 'frames in rigid contact',
                  rebuilds=Rebuilds.OUTPUTS | Rebuilds.WRENCH_INPUTS | Rebuilds.BASE_FILTER,
                  fits_model=True),
    ParameterSpec('contact_model', Kind.STRING, 'point',
                  '"point" (3 rows per contact) or "surface" (6 rows)',
                  rebuilds=Rebuilds.OUTPUTS, choices=('point', 'surface')),
    ParameterSpec('reference_frame', Kind.STRING, 'LOCAL_WORLD_ALIGNED',
                  'residual and Jacobian frame: LOCAL_WORLD_ALIGNED, LOCAL or WORLD',
                  rebuilds=Rebuilds.OUTPUTS, choices=('LOCAL_WORLD_ALIGNED', 'LOCAL', 'WORLD')),
    ParameterSpec('publish_rate', Kind.DOUBLE, 0.0, 'output rate [Hz]; 0 = on each joint state',
                  rebuilds=Rebuilds.RATE_TIMER, quantity=RATE),
    ParameterSpec('odom_timeout', Kind.DOUBLE, 0.1,
                  '|odometry age| [s] vs the joint state above which inputs warn',
                  rebuilds=Rebuilds.OUTPUTS, quantity=DURATION),
    ParameterSpec('slip_threshold', Kind.DOUBLE, 0.05,
                  'contact velocity norm [m/s] above which contacts warn',
                  rebuilds=Rebuilds.OUTPUTS, quantity=SPEED),
    ParameterSpec('publish_jacobians', Kind.BOOL, False,
                  'also publish the stacked contact Jacobian',
                  rebuilds=Rebuilds.OUTPUTS),
    ParameterSpec('require_all_joints', Kind.BOOL, True,
                  'publish only once every movable joint has arrived'),
    ParameterSpec('contact_detection', Kind.STRING, 'fixed',
                  'stance of each contact: "fixed" (always), "wrench" or "effort"',
                  rebuilds=Rebuilds.OUTPUTS | Rebuilds.WRENCH_INPUTS,
                  fits_model=True, choices=('fixed', 'wrench', 'effort')),
    ParameterSpec('contact_force_on', Kind.DOUBLE, 0.0,
                  'normal force [N] above which a contact is in contact; 0 = m g / (2 n)',
                  rebuilds=Rebuilds.OUTPUTS, fits_model=True,
                  quantity=FORCE),
    ParameterSpec('contact_force_off', Kind.DOUBLE, 0.0,
                  'normal force [N] below which a contact leaves contact; 0 = m g / (4 n)',
                  rebuilds=Rebuilds.OUTPUTS, fits_model=True,
                  quantity=FORCE),
    ParameterSpec('publish_leg_odometry', Kind.BOOL, False,
                  'publish the base twist that brings the stance contacts to rest',
                  rebuilds=Rebuilds.OUTPUTS),
    ParameterSpec('task_frames', Kind.STRING_LIST, (),
                  'frames whose pose, twist (and Jacobian) are published for controllers',
                  rebuilds=Rebuilds.OUTPUTS, fits_model=True),
    ParameterSpec('publish_drift', Kind.BOOL, False,
                  'also publish Jdot v of the contacts and task frames',
                  rebuilds=Rebuilds.OUTPUTS),
    ParameterSpec('publish_momentum', Kind.BOOL, False,
                  'also publish the centroidal angular momentum (and its matrix)',
                  rebuilds=Rebuilds.OUTPUTS),
    ParameterSpec('markers_rate', Kind.DOUBLE, 30.0, 'RViz markers rate [Hz]; 0 = off',
                  rebuilds=Rebuilds.OUTPUTS, quantity=RATE),
    ParameterSpec('base_source', Kind.STRING, 'odometry',
                  'the base from "odometry" (the odom topic) or "imu" (estimated: imu + legs)',
                  rebuilds=Rebuilds.BASE | Rebuilds.OUTPUTS | Rebuilds.BASE_FILTER
                  | Rebuilds.IMU_INPUT, choices=('odometry', 'imu')),
    ParameterSpec('use_imu_orientation', Kind.BOOL, False,
                  "start the base filter from the IMU's orientation (else roll and pitch "
                  'from gravity, yaw 0)', rebuilds=Rebuilds.BASE_FILTER),
    ParameterSpec('imu_gyro_noise', Kind.DOUBLE, 3e-4,
                  'gyro noise density [rad/s/sqrt(Hz)]', rebuilds=Rebuilds.BASE_FILTER,
                  quantity=noise('[rad/s/sqrt(Hz)]')),
    ParameterSpec('imu_accel_noise', Kind.DOUBLE, 2e-3,
                  'accelerometer noise density [m/s^2/sqrt(Hz)]',
                  rebuilds=Rebuilds.BASE_FILTER, quantity=noise('[m/s^2/sqrt(Hz)]')),
    ParameterSpec('imu_gyro_bias_walk', Kind.DOUBLE, 2e-5,
                  'gyro bias random walk [rad/s^2/sqrt(Hz)]', rebuilds=Rebuilds.BASE_FILTER,
                  quantity=noise('[rad/s^2/sqrt(Hz)]')),
    ParameterSpec('imu_accel_bias_walk', Kind.DOUBLE, 3e-4,
                  'accelerometer bias random walk [m/s^3/sqrt(Hz)]',
                  rebuilds=Rebuilds.BASE_FILTER, quantity=noise('[m/s^3/sqrt(Hz)]')),
    ParameterSpec('joint_velocity', Kind.STRING, 'auto',
                  'joint velocities "measured", "estimated" from positions, or "auto" '
                  '(estimated where a message has none)', rebuilds=Rebuilds.OUTPUTS,
                  choices=('measured', 'estimated', 'auto')),
    ParameterSpec('joint_velocity_cutoff', Kind.DOUBLE, 30.0,
                  'cutoff [Hz] of the low-pass on differenced joint positions',
                  rebuilds=Rebuilds.OUTPUTS, quantity=CUTOFF),
    ParameterSpec('joint_position_noise', Kind.DOUBLE, 1e-3,
                  'joint position noise [rad or m] (kinematic covariances)',
                  rebuilds=Rebuilds.OUTPUTS | Rebuilds.BASE_FILTER, quantity=noise('[rad or m]')),
    ParameterSpec('joint_velocity_noise', Kind.DOUBLE, 0.05,
                  'noise [rad/s or m/s] of measured joint velocities (leg odometry covariance)',
                  rebuilds=Rebuilds.OUTPUTS, quantity=noise('[rad/s or m/s]')),
)
SPEC = {spec.name: spec for spec in SPECS}


def rebuilt_by(names) -> Rebuilds:
    """Return what a change of the parameters `names` invalidates."""
    rebuilds = Rebuilds.NOTHING
    for name in names:
        rebuilds |= SPEC[name].rebuilds
    return rebuilds


def fits_model(names) -> bool:
    """Tell whether a change of `names` is to be checked against the model."""
    return any(SPEC[name].fits_model for name in names)


@dataclass(frozen=True)
class Config:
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
    contact_detection: ContactDetection
    contact_force_on: float
    contact_force_off: float
    publish_leg_odometry: bool
    task_frames: tuple
    publish_drift: bool
    publish_momentum: bool
    markers_rate: float
    base_source: str
    use_imu_orientation: bool
    imu_gyro_noise: float
    imu_accel_noise: float
    imu_gyro_bias_walk: float
    imu_accel_bias_walk: float
    joint_velocity: str
    joint_velocity_cutoff: float
    joint_position_noise: float
    joint_velocity_noise: float


def coerce(name: str, value: Any) -> Any:
    """
    Return `value` as parameter `name` holds it; ConfigError naming the expected type if unfit.

    What the `ros2` command line and YAML send: an integer for a double (`50`), an empty list
    of any element type for a string list (`[]` arrives as a bool array, or from a params file
    as no value at all), and no value for the default.
    """
    spec = SPEC.get(name)
    if spec is None:
        raise ConfigError(f'unknown parameter "{name}"')
    if value is None:
        return spec.default
    kind = spec.kind
    if kind is Kind.DOUBLE and isinstance(value, (int, float)) and not isinstance(value, bool):
        return float(value)
    if kind is Kind.STRING and isinstance(value, str):
        return _spelled(spec, value)
    if kind is Kind.BOOL and isinstance(value, bool):
        return value
    if kind is Kind.STRING_LIST and isinstance(value, (list, tuple, array)):
        if all(isinstance(item, str) for item in value):
            return tuple(value)
    raise ConfigError(f'parameter "{name}" must be a {kind.value}, got {_described(value)}')


def config_from_values(values: Mapping[str, Any]) -> Config:
    """Validate parameter values (defaults for those not given) into a Config."""
    merged = {spec.name: spec.default for spec in SPECS}
    merged.update({name: coerce(name, value) for name, value in values.items()})
    for spec in SPECS:
        check_value(spec, merged[spec.name])
    on, off = merged['contact_force_on'], merged['contact_force_off']
    if on and off and off >= on:
        raise ConfigError(f'parameter "contact_force_off" ({off:g} N) must be below '
                          f'"contact_force_on" ({on:g} N)')
    if merged['base_source'] == 'imu' and not merged['floating_base']:
        raise ConfigError('parameter "base_source": "imu" estimates a floating base; '
                          'floating_base is false')
    if merged['base_source'] == 'imu' and not merged['contact_frames']:
        raise ConfigError('parameter "base_source": "imu" needs contact_frames (the stance '
                          'legs correct the IMU)')
    merged['contact_model'] = parse_contact_model(merged['contact_model'])
    merged['contact_detection'] = parse_contact_detection(merged['contact_detection'])
    return Config(**merged)


def config_values(config: Config) -> dict:
    """Return a Config as the parameter values it was made from (enums by their names)."""
    values = dict(vars(config))
    values['contact_model'] = config.contact_model.name.lower()
    values['contact_detection'] = config.contact_detection.value
    return values


def check_value(spec: ParameterSpec, value: Any) -> None:
    """Raise ConfigError where a value of the right type cannot be used as its spec says."""
    name = spec.name
    if spec.quantity is not None:
        refusal = spec.quantity.refusal(name, value)
        if refusal:
            raise ConfigError(refusal)
    if spec.choices and value not in spec.choices:
        raise ConfigError(f'parameter "{name}": "{value}" is not one of '
                          f'{", ".join(spec.choices)}')
    if spec.frame_id and value:
        if value.startswith('/'):
            raise ConfigError(f'parameter "{name}": a frame id does not start with "/" (tf2 '
                              f'refuses "{value}")')
        if any(character.isspace() for character in value):
            raise ConfigError(f'parameter "{name}": a frame id holds no white space (tf2 '
                              f'refuses "{value}")')
    if spec.kind is Kind.STRING_LIST:
        for i, item in enumerate(value):
            if item in value[:i]:
                raise ConfigError(f'parameter "{name}" names "{item}" twice')


def _spelled(spec: ParameterSpec, value: str) -> str:
    """Return an enum's value in its documented spelling where it matches in any case."""
    for choice in spec.choices:
        if value.lower() == choice.lower():
            return choice
    return value


def check_tokens(parameter: str, frames: tuple) -> None:
    """Refuse two frames whose topic tokens collide: they would share a topic."""
    seen = {}
    for frame in frames:
        token = topic_token(frame)
        if token in seen:
            raise ConfigError(f'parameter "{parameter}": "{seen[token]}" and "{frame}" '
                              f'both become topic token "{token}"')
        seen[token] = frame


def _described(value: Any) -> str:
    text = repr(value)
    return f'{type(value).__name__} {text if len(text) <= 60 else text[:57] + "..."}'
