# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The parameters: specs, validated values, what fits a model, and the model they build."""
