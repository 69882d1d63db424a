# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Topic name tokens derived from frame names."""

import re

_NOT_TOKEN = re.compile(r'[^A-Za-z0-9_]+')
_REPEATED = re.compile(r'__+')


def topic_token(frame: str) -> str:
    """
    Turn a frame name into one ROS name token.

    Characters outside [A-Za-z0-9_] become `_`, repeated `_` collapse to one, and a token that
    would start with a digit (or be empty) gets a leading `_`. `l_sole` stays `l_sole`;
    `foot.left-1` becomes `foot_left_1`; `3d/cam` becomes `_3d_cam`.
    """
    token = _REPEATED.sub('_', _NOT_TOKEN.sub('_', frame))
    if not token or token[0].isdigit():
        token = '_' + token.lstrip('_')
    return token


def wrench_topic(frame: str) -> str:
    """Return the input topic of one contact's measured wrench: `contacts/<token>/wrench`."""
    return f'contacts/{topic_token(frame)}/wrench'
