# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
The health report: a snapshot taken from the processor, and a pure builder of the message.

Status names carry the node's fully qualified name (`/robot1/wbk: inputs`), as diagnostic
aggregators expect of several robots; `hardware_id` is the robot's model name.
"""

from dataclasses import dataclass
import time
from typing import Optional

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

from wbk_ros.core import ContactDetection
from wbk_ros.core.contacts import IN_CONTACT, STATE_NAMES
from wbk_ros.pipeline.health.base_status import base_status
from wbk_ros.pipeline.health.snapshot import ProcessorSnapshot
from wbk_ros.pipeline.ingest.processor import InputProcessor

OK, WARN, ERROR, STALE = (DiagnosticStatus.OK, DiagnosticStatus.WARN, DiagnosticStatus.ERROR,
                          DiagnosticStatus.STALE)
RATE_SHORTFALL = 0.95
"""Inputs WARN when the joint-state rate taken is below this share of the rate sent."""
SILENT_PERIODS = 2.0
"""Joint states have stopped when none came for this many report periods (and odom_timeout)."""


@dataclass(frozen=True)
class Status:
    """One DiagnosticStatus, before it becomes a message."""

    level: int
    message: str
    values: dict


@dataclass(frozen=True)
class HealthSnapshot:
    """What the report says, taken once per period."""

    model: Status
    inputs: Status
    contacts: Status
    compute: Status
    hardware_id: str
    base: Optional[Status] = None
    """The base estimate's status under base_source imu; None otherwise."""


def take_snapshot(processor: InputProcessor, period_s: float,
                  now_ns: Optional[int] = None) -> HealthSnapshot:
    """Read the processor's snapshot; the period's rates and timings start anew."""
    now_ns = time.monotonic_ns() if now_ns is None else now_ns
    snapshot = processor.snapshot()
    model = snapshot.model
    stale = _no_update(snapshot, period_s, now_ns)
    base = (None if snapshot.base_filter is None
            else Status(*base_status(snapshot, period_s, now_ns, OK, WARN)))
    return HealthSnapshot(_model(snapshot), _inputs(snapshot, period_s, now_ns),
                          stale or _contacts(snapshot), stale or _compute(snapshot),
                          model.name if model else '', base)


def _silent_s(snapshot: ProcessorSnapshot, period_s: float, now_ns: int) -> Optional[float]:
    """Return for how long joint states have stopped [s]; None while they come."""
    meter = snapshot.health.joint_states
    silent = meter.age_s(now_ns)
    if meter.total and silent > max(SILENT_PERIODS * period_s, snapshot.config.odom_timeout):
        return silent
    return None


def _no_update(snapshot: ProcessorSnapshot, period_s: float, now_ns: int) -> Optional[Status]:
    """
    Return the STALE status of what depends on updates, with its cause first.

    Stale: joint states stopped (SILENT_PERIODS); updates on a base further than odom_timeout from
    the joint state; joint states that keep coming and give no update. Before the first joint
    state nothing is stale.
    """
    health, config = snapshot.health, snapshot.config
    last, received = snapshot.last_update_ns, health.joint_states.last_receipt_ns
    if snapshot.model_problem or not health.joint_states.total:
        return None
    silent = _silent_s(snapshot, period_s, now_ns)
    if silent is not None:
        return Status(STALE, f'no joint states for {silent:.3f} s', {})
    pairing = snapshot.odometry_age_s
    if (config.floating_base and snapshot.base_filter is None and pairing is not None
            and abs(pairing) > config.odom_timeout):
        cause = snapshot.odometry_refused or (
            f'no odometry for {health.odometry.age_s(now_ns):.3f} s')
        side = 'older' if pairing > 0 else 'newer'
        return Status(STALE, f'{cause}: the base is {abs(pairing):.3f} s {side} than the '
                             'joint state', {})
    if last is not None and (received <= last or now_ns - last <= config.odom_timeout * 1e9):
        return None
    since = 'yet' if last is None else f'for {(now_ns - last) * 1e-9:.3f} s'
    why = (f'joint states refused: {snapshot.joint_states_refused}'
           if snapshot.joint_states_refused else '; '.join(snapshot.awaiting) or 'no update')
    return Status(STALE, f'no update {since}: {why}', {})


def diagnostics_message(snapshot: HealthSnapshot, node_name: str, stamp) -> DiagnosticArray:
    """Build the DiagnosticArray of a snapshot, statuses named `<node_name>: <part>`."""
    msg = DiagnosticArray()
    msg.header.stamp = stamp
    msg.status = [
        DiagnosticStatus(level=status.level, name=f'{node_name}: {part}', message=status.message,
                         hardware_id=snapshot.hardware_id,
                         values=[KeyValue(key=key, value=str(value))
                                 for key, value in status.values.items()])
        for part, status in (('model', snapshot.model), ('inputs', snapshot.inputs),
                             ('contacts', snapshot.contacts), ('compute', snapshot.compute),
                             ('base estimate', snapshot.base)) if status is not None]
    return msg


def _model(snapshot: ProcessorSnapshot) -> Status:
    model = snapshot.model
    if model is None:
        return Status(WARN, 'awaiting ' + snapshot.model_problem, {})
    values = {'name': model.name, 'nq': model.nq, 'nv': model.nv,
              'links': len(model.link_names), 'movable joints': len(model.joint_names),
              'mimic joints': f'{len(model.mimic_joint_names)} '
                              f'({"driven here" if model.coupling else "by Pinocchio"})',
              'published links': snapshot.published_links,
              'mass [kg]': f'{model.mass:.3f}',
              'CoM': ('published' if model.mass > 0
                      else 'not published: the model has no mass (no <inertial> in its URDF)'),
              'descriptions refused': snapshot.health.events['description_rejected']}
    if snapshot.model_problem:
        return Status(ERROR, snapshot.model_problem, values)
    return Status(OK, f'model "{model.name}" loaded', values)


def _inputs(snapshot: ProcessorSnapshot, period_s: float, now_ns: int) -> Status:
    health, config = snapshot.health, snapshot.config
    taken, sent = health.joint_states.take_rates(period_s)
    odom_rate, _ = health.odometry.take_rates(period_s)
    wrench_rate, _ = health.wrenches.take_rates(period_s)
    values = {
        'joint_states rate [Hz]': f'{taken:.1f}',
        'joint_states sent [Hz]': f'{sent:.1f}',
        'joint_states age [s]': f'{health.joint_states.age_s(now_ns):.3f}',
        'odom rate [Hz]': f'{odom_rate:.1f}',
        'odom age [s]': f'{health.odometry.age_s(now_ns):.3f}',
        'unknown joint names ignored': ' '.join(sorted(health.unknown_names)),
    }
    if config.contact_detection is ContactDetection.WRENCH:
        values['wrenches rate [Hz]'] = f'{wrench_rate:.1f}'
    if snapshot.estimated_velocities:
        values['joint velocities estimated from positions'] = (
            f'{len(snapshot.estimated_velocities)}: {" ".join(snapshot.estimated_velocities)}')
    values.update({f'rejected: {reason}': count
                   for reason, count in sorted(health.rejected.items())})
    values.update({f'event: {event}': count for event, count in sorted(health.events.items())
                   if event != 'description_rejected'})
    awaited = snapshot.awaiting
    values['awaiting'] = '; '.join(awaited)
    pairing = snapshot.odometry_age_s
    if pairing is not None:
        values['odom age vs joint state [s]'] = f'{pairing:.3f}'
    silent = _silent_s(snapshot, period_s, now_ns)
    if silent is not None:
        return Status(WARN, f'no joint states for {silent:.3f} s', values)
    refused = snapshot.joint_states_refused
    if snapshot.odometry_refused and not refused:
        return Status(WARN, snapshot.odometry_refused, values)
    if refused:
        count = health.rejected[refused]
        return Status(WARN, f'joint states refused: {refused} ({count} since start)', values)
    if awaited:
        return Status(WARN, 'awaiting ' + '; '.join(awaited), values)
    if sent > 0 and taken < RATE_SHORTFALL * sent:
        return Status(WARN, f'joint states lost before they were taken: {taken:.0f} of '
                            f'{sent:.0f} Hz (an executor that cannot keep up?)', values)
    if snapshot.base_filter is not None:
        return Status(OK, 'inputs flowing', values)
    if config.floating_base and health.odometry.age_s(now_ns) > config.odom_timeout:
        return Status(WARN, 'no odometry for longer than odom_timeout', values)
    if config.floating_base and pairing is not None and abs(pairing) > config.odom_timeout:
        side = 'older' if pairing > 0 else 'newer'
        return Status(WARN, f'odometry {abs(pairing):.3f} s {side} than the joint state '
                            '(beyond odom_timeout)', values)
    return Status(OK, 'inputs flowing', values)


def _contacts(snapshot: ProcessorSnapshot) -> Status:
    contacts, config = snapshot.contacts, snapshot.config
    if contacts is None:
        return Status(OK, 'no contact frames', {})
    values = {'detection': contacts.detection, 'slips since start': contacts.slips}
    if contacts.measures_forces:
        values.update({'contact_force_on [N]': f'{contacts.force_on:.1f}',
                       'contact_force_off [N]': f'{contacts.force_off:.1f}',
                       'stale wrenches': contacts.stale_count})
    for i, (frame, state) in enumerate(zip(contacts.frames, contacts.states)):
        values[f'{frame} state'] = STATE_NAMES[state]
        if contacts.measures_forces:
            values[f'{frame} normal force [N]'] = f'{contacts.normal_forces[i]:.1f}'
    margin = contacts.support_margin
    if margin is not None:
        values['CoM to support polygon edge [m]'] = (
            margin if isinstance(margin, str) else f'{margin:.3f}')
    unknown = '; '.join(f'{frame}: {why}' for frame, why in contacts.unknown)
    if unknown:
        values['unknown'] = unknown
    norms = contacts.residual_norms
    if norms is None:
        lacking = snapshot.joints_without_velocity
        reason = (f'no velocity for {len(lacking)} joints: {" ".join(lacking)}' if lacking
                  else 'no base twist')
        values['frames'] = ' '.join(contacts.frames)
        if unknown:
            return Status(WARN, f'unknown: {unknown}; residuals not published: {reason}',
                          values)
        return Status(OK, f'residuals not published: {reason}', values)
    values.update({f'{frame} |J_c v| [m/s]': f'{norm:.3g}'
                   for frame, norm in zip(contacts.frames, norms)})
    slipping = [frame for frame, norm, state in zip(contacts.frames, norms, contacts.states)
                if norm > config.slip_threshold and state == IN_CONTACT]
    if slipping:
        return Status(WARN, 'in contact and above slip_threshold: ' + ' '.join(slipping)
                      + (f'; unknown: {unknown}' if unknown else ''), values)
    if unknown:
        return Status(WARN, f'unknown: {unknown}', values)
    standing = sum(1 for state in contacts.states if state == IN_CONTACT)
    return Status(OK, f'{standing} of {len(contacts.frames)} in contact, none slips', values)


def _compute(snapshot: ProcessorSnapshot) -> Status:
    compute = snapshot.compute
    if not compute.timed:
        return Status(OK, 'offline: update times not measured',
                      {'updates': compute.total_count})
    mean, worst = compute.take()
    return Status(OK, f'mean {mean * 1e6:.0f} us per update', {
        'mean [us]': f'{mean * 1e6:.1f}', 'max [us]': f'{worst * 1e6:.1f}',
        'updates': compute.total_count})
