# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Reports: one run's plot and numbers, a batch's fleet summary."""
