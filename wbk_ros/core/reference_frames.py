# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Names of Jacobian reference frames and contact models, parsed from configuration strings."""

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
