# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Names of reference frames, contact models and detections, parsed from configuration strings."""

import enum

import pinocchio as pin

from wbk_ros.core.errors import ConfigError

REFERENCE_FRAMES = {
    'LOCAL': pin.ReferenceFrame.LOCAL,
    'WORLD': pin.ReferenceFrame.WORLD,
    'LOCAL_WORLD_ALIGNED': pin.ReferenceFrame.LOCAL_WORLD_ALIGNED,
}


class ContactModel(enum.Enum):
    """How many constraint rows a contact frame contributes."""

    POINT = 3
    """Point contact: the 3 linear rows, the contact point's velocity."""
    SURFACE = 6
    """Surface contact: all 6 rows, linear then angular."""

    @property
    def rows(self) -> int:
        """Constraint rows per contact."""
        return self.value


class ContactDetection(enum.Enum):
    """Where a contact's stance comes from."""

    FIXED = 'fixed'
    """Every contact frame is in contact, always."""
    WRENCH = 'wrench'
    """The normal force of a measured wrench (a foot force-torque sensor), per contact."""
    EFFORT = 'effort'
    """Contact forces estimated from the joint efforts, quasi-statically."""


def parse_contact_detection(name: 'str | ContactDetection') -> ContactDetection:
    """Return the contact detection called `name` ("fixed", "wrench" or "effort")."""
    if isinstance(name, ContactDetection):
        return name
    try:
        return ContactDetection(str(name).lower())
    except ValueError:
        raise ConfigError(f'contact detection {name!r} is not one of fixed, wrench, effort'
                          ) from None


def parse_reference_frame(name: 'str | pin.ReferenceFrame') -> pin.ReferenceFrame:
    """Return the Pinocchio reference frame called `name` (LOCAL, WORLD, LOCAL_WORLD_ALIGNED)."""
    if isinstance(name, pin.ReferenceFrame):
        return name
    try:
        return REFERENCE_FRAMES[name]
    except (KeyError, TypeError):
        raise ConfigError(
            f'reference frame {name!r} is not one of {", ".join(REFERENCE_FRAMES)}') from None


def parse_contact_model(name: 'str | ContactModel') -> ContactModel:
    """Return the contact model called `name` ("point" or "surface")."""
    if isinstance(name, ContactModel):
        return name
    try:
        return ContactModel[str(name).upper()]
    except KeyError:
        raise ConfigError(f'contact model {name!r} is not one of point, surface') from None
