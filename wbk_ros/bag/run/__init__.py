# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""One run: its settings, the driver, its events, progress and parameters."""
