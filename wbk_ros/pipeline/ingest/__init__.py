# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Inputs in: the processor that takes input bytes, its streams, fast paths and listeners."""
