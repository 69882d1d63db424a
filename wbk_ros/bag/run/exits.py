# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""wbk_bag's exit codes."""

EXIT_REFUSED, EXIT_DAMAGED, EXIT_INTERRUPTED = 1, 2, 130
"""Refused before processing; the bag is damaged (output valid up to there); Ctrl-C."""
