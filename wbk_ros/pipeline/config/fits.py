# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Whether parameters fit a model: the frames they name, their topic tokens, the thresholds."""

from wbk_ros.core import ConfigError, FrameError, RobotModel
from wbk_ros.pipeline.config.parameters import check_tokens, Config
from wbk_ros.pipeline.estimate.stance import check_thresholds

FRAME_ROLES = (('links', 'link'), ('contact_frames', 'contact frame'),
               ('task_frames', 'task frame'))
"""Parameters naming frames of the model, and the role a refusal names them by."""


class DoesNotFit(ConfigError):
    """Parameters do not fit the model; `problems` maps each parameter to why, in order."""

    def __init__(self, problems: dict):
        super().__init__('; '.join(problems.values()))
        self.problems = problems


def check_fits(model: RobotModel, config: Config) -> None:
    """
    Raise DoesNotFit naming every parameter that does not fit the model.

    Per parameter, the first reason: a frame the model lacks; then frames whose topic tokens
    collide; then thresholds that do not fit its mass.
    """
    problems = fit_problems(model, config)
    if problems:
        raise DoesNotFit(problems)


def fit_problems(model: RobotModel, config: Config) -> dict:
    """Return {parameter: why} of every parameter that does not fit the model ({} if all do)."""
    problems = frame_problems(model, config)
    for parameter in ('contact_frames', 'task_frames'):
        try:
            check_tokens(parameter, getattr(config, parameter))
        except ConfigError as error:
            problems.setdefault(parameter, str(error))
    try:
        check_thresholds(model, config)
    except ConfigError as error:
        parameter = ('contact_force_off' if config.contact_force_off else 'contact_force_on'
                     if config.contact_force_on else 'contact_detection')
        problems.setdefault(parameter, str(error))
    return problems


def frame_problems(model: RobotModel, config: Config) -> dict:
    """Return {parameter: why} for each parameter naming a frame the model lacks or cannot use."""
    problems = {}
    try:
        model.root_from_frame(config.base_frame or model.root_link, 'base frame')
    except FrameError as error:
        problems['base_frame'] = f'parameter "base_frame": {error}'
    for parameter, role in FRAME_ROLES:
        for name in getattr(config, parameter):
            try:
                model.frame_id(name, role)
            except FrameError as error:
                problems[parameter] = f'parameter "{parameter}": {error}'
                break
    return problems
