# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
Frame names as a ROS user means them: the URDF link of that name first.

URDFs often give a link and a joint the same name (ANYmal's `LF_HAA`, a `gripper` link behind
a `gripper` joint); Pinocchio then holds several frames of that name and its `getFrameId(name)`
refuses them all. A name means the link (BODY frame) of that name; only a name that is no link
may name another frame (a joint, fixed-joint or operational frame), and a name that is then
still ambiguous is refused with its candidates.
"""

import pinocchio as pin

from wbk_ros.core.errors import FrameError


class FrameResolver:
    """Resolves frame names of one Pinocchio model to frame ids."""

    def __init__(self, pin_model: pin.Model, model_name: str):
        self._model_name = model_name
        self._candidates: dict = {}
        """Frame name -> [(frame id, frame type), ...] in model order."""
        for frame_id, frame in enumerate(pin_model.frames):
            self._candidates.setdefault(frame.name, []).append((frame_id, frame.type))

    def frame_id(self, name: str, role: str = 'frame') -> int:
        """Frame id of `name` in its `role` ("link", "contact frame", ...); FrameError if none."""
        found = self._candidates.get(name) if isinstance(name, str) else None
        if not found:
            raise FrameError(f'{role} "{name}" not found in robot model "{self._model_name}"')
        links = [frame_id for frame_id, kind in found if kind == pin.FrameType.BODY]
        if len(links) == 1:
            return links[0]
        if len(found) == 1:
            return found[0][0]
        kinds = ', '.join(f'{kind.name.lower()} frame {frame_id}' for frame_id, kind in found)
        raise FrameError(f'{role} "{name}" is ambiguous in robot model "{self._model_name}": '
                         f'it names {kinds}; rename one of them')
