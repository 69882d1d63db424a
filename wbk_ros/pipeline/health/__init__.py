# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The pipeline's health: counters, snapshots and the diagnostics they become."""
