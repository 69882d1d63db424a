# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The node's health as a DiagnosticArray: model, inputs, contacts, compute."""

import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

OK, WARN, ERROR = DiagnosticStatus.OK, DiagnosticStatus.WARN, DiagnosticStatus.ERROR


def _status(name: str, level: int, message: str, values: dict, hardware_id: str):
    return DiagnosticStatus(
        level=level, name=name, message=message, hardware_id=hardware_id,
        values=[KeyValue(key=key, value=str(value)) for key, value in values.items()])


class DiagnosticsReport:
    """Builds the 1 Hz report from what the node holds."""

    def __init__(self, node):
        self.node = node

    def build(self, period_s: float) -> DiagnosticArray:
        node = self.node
        hardware = node.model.name if node.model else ''
        prefix = node.get_name()
        msg = DiagnosticArray()
        msg.header.stamp = node.get_clock().now().to_msg()
        msg.status = [
            _status(f'{prefix}: model', *self._model(), hardware),
            _status(f'{prefix}: inputs', *self._inputs(period_s), hardware),
            _status(f'{prefix}: contacts', *self._contacts(), hardware),
            _status(f'{prefix}: compute', *self._compute(), hardware),
        ]
        return msg

    def _model(self) -> tuple:
        node = self.node
        if node.model is None:
            return WARN, node.model_problem, {}
        model, pipeline = node.model, node.pipeline
        values = {'name': model.name, 'nq': model.nq, 'nv': model.nv,
                  'links': len(model.link_names), 'movable joints': len(model.joint_names),
                  'published links': len(pipeline.kinematics.link_names) if pipeline else 0,
                  'descriptions refused': node.health.events['description_rejected']}
        if pipeline is None:
            return ERROR, node.model_problem, values
        return OK, f'model "{model.name}" loaded', values

    def _inputs(self, period_s: float) -> tuple:
        node, health = self.node, self.node.health
        now = time.monotonic_ns()
        values = {
            'joint_states rate [Hz]': f'{health.joint_states.take_rate(period_s):.1f}',
            'joint_states age [s]': f'{health.joint_states.age_s(now):.3f}',
            'odom rate [Hz]': f'{health.odometry.take_rate(period_s):.1f}',
            'odom age [s]': f'{health.odometry.age_s(now):.3f}',
            'unknown joint names ignored': ' '.join(sorted(health.unknown_names)),
        }
        values.update({f'rejected: {reason}': count
                       for reason, count in sorted(health.rejected.items())})
        values.update({f'event: {event}': count for event, count in sorted(health.events.items())
                       if event != 'description_rejected'})
        awaited = self._awaited(now)
        values['awaiting'] = '; '.join(awaited)
        pairing = node.odometry_age_s()
        if pairing is not None:
            values['odom age vs joint state [s]'] = f'{pairing:.3f}'
        if awaited:
            return WARN, 'awaiting ' + '; '.join(awaited), values
        if node.config.floating_base and (
                health.odometry.age_s(now) > node.config.odom_timeout
                or (pairing is not None and pairing > node.config.odom_timeout)):
            return WARN, 'odometry older than odom_timeout', values
        return OK, 'inputs flowing', values

    def _awaited(self, now_ns: int) -> list:
        node, pipeline = self.node, self.node.pipeline
        if pipeline is None:
            return [node.model_problem or 'robot_description']
        awaited = []
        missing = pipeline.state.missing_joints
        if missing and node.config.require_all_joints:
            awaited.append(f'joint_states for {len(missing)} joints: {" ".join(missing)}')
        if not pipeline.state.base_known:
            awaited.append('odom')
        return awaited

    def _contacts(self) -> tuple:
        node, pipeline = self.node, self.node.pipeline
        if pipeline is None or not node.config.contact_frames:
            return OK, 'no contact frames', {}
        norms = pipeline.residual_norms
        if norms is None:
            return OK, 'no joint velocities: residuals not published', {
                'frames': ' '.join(node.config.contact_frames)}
        values = {f'{frame} |J_c v| [m/s]': f'{norm:.3g}'
                  for frame, norm in zip(node.config.contact_frames, norms)}
        slipping = [frame for frame, norm in zip(node.config.contact_frames, norms)
                    if norm > node.config.slip_threshold]
        if slipping:
            return WARN, 'above slip_threshold: ' + ' '.join(slipping), values
        return OK, 'contacts hold', values

    def _compute(self) -> tuple:
        compute = self.node.compute
        mean, worst = compute.take()
        return OK, f'mean {mean * 1e6:.0f} us per update', {
            'mean [us]': f'{mean * 1e6:.1f}', 'max [us]': f'{worst * 1e6:.1f}',
            'updates': compute.total_count}
