# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The CDR wire format: input messages read from bytes, output messages kept as bytes."""
