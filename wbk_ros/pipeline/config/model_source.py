# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The one place a model is built from the parameters: robot_description, else urdf_path."""

from typing import Optional

from wbk_ros.core import RobotModel
from wbk_ros.pipeline.config.parameters import Config


def model_of(config: Config) -> Optional[RobotModel]:
    """Build the model the parameters give; None where the description topic is to give it."""
    if config.robot_description:
        return description_model(config.robot_description, config)
    if config.urdf_path:
        return RobotModel.from_file(config.urdf_path, config.floating_base)
    return None


def description_model(xml: str, config: Config) -> RobotModel:
    """Build the model of a URDF text with the configured root (ModelError if unusable)."""
    return RobotModel.from_xml(xml, config.floating_base)
