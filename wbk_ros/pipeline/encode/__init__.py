# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Results out: the outputs, their topic names and the messages they are written into."""
