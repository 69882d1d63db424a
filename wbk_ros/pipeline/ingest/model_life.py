# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
The model's life in the processor: taken, refused, rebuilt; what a parameter change rebuilds.

The model lives until a new description; the state (joint values, base) with the model, its
base until `base_frame` changes; estimator and encoder until a parameter that rebuilds the
outputs changes (ParameterSpec.rebuilds).
"""

from wbk_ros.core import ModelError, RobotModel, RobotState
from wbk_ros.estimation.joint_velocity import JointVelocityFilter
from wbk_ros.pipeline.config.fits import check_fits, DoesNotFit
from wbk_ros.pipeline.config.model_source import description_model
from wbk_ros.pipeline.config.parameters import Config, Rebuilds, rebuilt_by
from wbk_ros.pipeline.encode.encoder import OutputEncoder
from wbk_ros.pipeline.estimate.estimator import Estimator
from wbk_ros.pipeline.estimate.imu_base import ImuBase
from wbk_ros.pipeline.estimate.stance import WrenchStance
from wbk_ros.pipeline.ingest.logs import guarded
from wbk_ros.wire.inputs import JointStateReader, OdometryReader


class ModelLife:
    """
    The model, state, estimator and encoder of an InputProcessor, each with what ends it.

    A part of InputProcessor (its base class): the attributes it uses are the processor's.
    """

    description = ''
    """The URDF text of the model in use, where it came as one."""

    def use_model(self, model: RobotModel, description: str = '') -> None:
        """
        Take a new model: new state and outputs; DoesNotFit if the parameters do not fit.

        `description` is its URDF text, where it came as one: the same text again changes
        nothing. The joint values and base held for the model before are kept where the new
        one has the same joints (a changed description of the same robot); stance and slips
        where it has the same contact frames.
        """
        if self.encoder is not None:
            self.encoder.retire()
        previous, previous_estimator = self.state, self.estimator
        self.description = description
        self.model, self.state, self.estimator, self.encoder = model, None, None, None
        self._take_wrench = None
        self.last_joint_stamp_ns = self.odom_stamp_ns = None
        self.pending = None
        self.streams.forget()
        self.repeats.forget()
        try:
            check_fits(model, self.config)
        except DoesNotFit as error:
            self.model_problem = str(error)
            raise
        self.state = RobotState(model, self.config.base_frame or None)
        if previous is not None:
            self.state.take_values(previous)
        self.imu_base = self._imu_base(self.config)
        if self.imu_base is not None:
            self.state.forget_base()
        self._take_velocity_filter(self._velocity_filter(self.config), self.config)
        self.estimator = previous_estimator
        if not model.mass > 0:
            self.log.warning(f'model "{model.name}" has no mass (no <inertial> in its URDF): '
                             'the CoM is not published')
        self._build_outputs()
        self.log.info(f'model "{model.name}": nq={model.nq} nv={model.nv} '
                      f'{len(self.estimator.kinematics.link_names)} links, '
                      f'contacts {list(self.config.contact_frames)}')
        for listener in self.listeners:
            listener.on_model(model)

    def reconfigure(self, config: Config, changed: set) -> None:
        """
        Apply new parameters, rebuilding only what the changed ones invalidate.

        All or nothing: the new estimator and encoder are built before anything is replaced,
        so an error while building them leaves the parameters and outputs in force as they were.
        """
        if self.model is None or self.state is None:
            self.config = config
            if self.model is not None:
                try:
                    self.use_model(self.model, self.description)
                except DoesNotFit as error:
                    self.log.error(f'model "{self.model.name}" does not fit the parameters: '
                                   f'{error}')
            return
        rebuilds = rebuilt_by(changed)
        if Rebuilds.OUTPUTS in rebuilds:
            estimator = Estimator(self.model, config, self.estimator)
            encoder = OutputEncoder(estimator, self.sink, config)
            velocity_filter = self._velocity_filter(config)
        if Rebuilds.BASE_FILTER in rebuilds:
            imu_base = self._imu_base(config)
        self.config = config
        if Rebuilds.BASE_FILTER in rebuilds and (imu_base is not None
                                                 or self.imu_base is not None):
            self.imu_base = imu_base
            self.state.forget_base()
            self.odom_stamp_ns = None
            self.repeats.forget_base()
        elif self.imu_base is not None:
            self.imu_base.timeout_ns = int(config.odom_timeout * 1e9)
        if Rebuilds.BASE in rebuilds:
            self.state.rebase(config.base_frame or None)
            self.odom_stamp_ns = None
            self.repeats.forget_base()
        if Rebuilds.OUTPUTS in rebuilds:
            self._take_velocity_filter(velocity_filter, config)
            self._take_outputs(estimator, encoder)

    def _imu_base(self, config: Config):
        """Return the base filter the configuration asks for (base_source imu), or None."""
        if config.base_source != 'imu' or not self.model.floating_base:
            return None
        return ImuBase(self.model, config, self.log.warning)

    def _velocity_filter(self, config: Config):
        """Return the joint velocity estimator, unless joint_velocity is measured."""
        if config.joint_velocity == 'measured':
            return None
        return JointVelocityFilter(self.model, config.joint_velocity_cutoff)

    def _take_velocity_filter(self, velocity_filter, config: Config) -> None:
        """Use a joint velocity estimator; measured velocities' variance from the parameters."""
        self.velocity_filter = velocity_filter
        self.state.velocity_variance[:] = config.joint_velocity_noise ** 2

    def _build_outputs(self) -> None:
        estimator = Estimator(self.model, self.config, self.estimator)
        self._take_outputs(estimator, OutputEncoder(estimator, self.sink, self.config))

    def _take_outputs(self, estimator: Estimator, encoder: OutputEncoder) -> None:
        old = self.encoder
        self.estimator, self.encoder = estimator, encoder
        stance = estimator.stance
        if stance.reads_efforts != self.joint_reader.with_efforts:
            self.joint_reader = JointStateReader(with_efforts=stance.reads_efforts)
            self.repeats.forget_joints()
        if estimator.contacts.with_leg_odometry != self.odometry_reader.with_twist_covariance:
            self.odometry_reader = OdometryReader(estimator.contacts.with_leg_odometry)
            self.repeats.forget_base()
        self._take_wrench = stance.take_wrench if isinstance(stance, WrenchStance) else None
        if old is not None:
            old.retire(keep=self.encoder.own_outputs)
        self.last_result = None
        self.model_problem = ''

    @guarded
    def on_description(self, xml: str) -> None:
        """Build the model of a robot_description message; a bad one keeps the old model."""
        if self.model is not None and xml == self.description:
            return
        try:
            model = description_model(xml, self.config)
        except ModelError as error:
            self.refuse_description(str(error))
            return
        try:
            self.use_model(model, xml)
        except DoesNotFit as error:
            self.log.error(f'model "{model.name}" does not fit the parameters: {error}')

    def refuse_description(self, reason: str) -> None:
        """Count and log a refused description."""
        self.health.events['description_rejected'] += 1
        kept = f'; keeping model "{self.model.name}"' if self.model else ''
        self.log.error(f'robot_description refused: {reason}{kept}')
