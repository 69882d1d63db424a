# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""wbk_demo: the demo humanoid stepping in place, its live status line, and a bag of it."""
