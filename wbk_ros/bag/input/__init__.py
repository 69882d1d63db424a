# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Reading a bag: MCAP and SQLite files, stamp order, read-ahead, the messages read."""
