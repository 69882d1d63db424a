# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Exception types of the core, one per failure family."""


class WbkError(Exception):
    """Base of every error raised by wbk_ros."""


class ModelError(WbkError):
    """The robot description cannot be turned into a model."""


class FrameError(WbkError):
    """A frame name is unknown to the model, or unfit for its role."""


class ConfigError(WbkError):
    """An option value is not one of the accepted values."""


class StateError(WbkError):
    """An input message is rejected; `reason` is the counter key it is reported under."""

    reason = 'invalid'


class UnusableFrameError(StateError):
    """A message's frame is not one the model can use: unknown, or moved by a joint."""

    reason = 'unusable_frame'


class LengthMismatchError(StateError):
    """Names and values of a joint message differ in length."""

    reason = 'length_mismatch'


class NonFiniteError(StateError):
    """An input value is NaN or infinite."""

    reason = 'non_finite'


class OutOfRangeError(StateError):
    """An input value is finite but larger in magnitude than any robot reaches."""

    reason = 'out_of_range'


class DuplicateNameError(StateError):
    """A joint message names one joint twice."""

    reason = 'duplicate_name'


class NoKnownJointsError(StateError):
    """A joint message names no joint the model drives (empty, or only unknown or mimic names)."""

    reason = 'no_known_joints'

    def __init__(self, message: str, unknown: tuple = ()):
        super().__init__(message)
        self.unknown = unknown
        """The names it carried that are no joints of the model."""


class ZeroQuaternionError(StateError):
    """An orientation quaternion has (near) zero norm."""

    reason = 'zero_quaternion'


class NonUnitQuaternionError(StateError):
    """An orientation quaternion is too far from unit norm to be normalized silently."""

    reason = 'non_unit_quaternion'


class VelocityUnknownError(WbkError):
    """A velocity quantity was asked for a state without velocities."""


class StaleKinematicsError(WbkError):
    """Kinematics were queried after a later update overwrote them."""
