# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Batches: the tasks, a local process pool, Ray."""
