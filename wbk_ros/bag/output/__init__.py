# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Writing the output safely: the sink, writers, /tf, MCAP storage and staged paths."""
