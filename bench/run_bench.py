# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
Benchmark every stage against its floor, measured in the same run; prints a table, writes JSON.

Stages: (1) raw Pinocchio floor, (2) core update, (3) node update from callback entry to the last
publish, (4) the lesson's numpy recursion, (5) end to end across processes against a relay,
(6) scaling with random trees, (7) node memory growth, (8) wbk_bag over a 60 s bag against
the copy floor, (9) a batch of 8 bags sequentially, on 2 jobs and on a local Ray instance,
(10) the base estimated from the IMU and the legs (bench/estimation.py).
"""

import json
import os
from pathlib import Path
import resource
import sys
import time

import numpy as np
import pinocchio as pin

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / 'test'))
os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
os.environ.setdefault('ROS_DOMAIN_ID', str(os.getpid() % 90 + 5))

import end_to_end  # noqa: E402, I100 (after the sys.path set-up)
import estimation  # noqa: E402
import fleet_batch  # noqa: E402
import libraries  # noqa: E402
import offline  # noqa: E402
from support.kinematics_reference import random_state  # noqa: E402
from support.lesson_recursion import Tree  # noqa: E402
from support.messages import joint_state, joint_values, odometry  # noqa: E402
from support.robots import robot_urdf  # noqa: E402
from wbk_ros.core import RobotModel, RobotState, WholeBodyKinematics  # noqa: E402

OFFLINE_SECONDS = 60.0
"""Length of the offline stage's bag [s]."""
ROBOTS = {
    'talos': ('talos_data/robots/talos_full_v2.urdf', 'base_link',
              ['left_sole_link', 'right_sole_link', 'gripper_left_base_link',
               'gripper_right_base_link']),
    'solo12': ('solo_description/robots/solo12.urdf', 'base_link',
               ['FL_FOOT', 'FR_FOOT', 'HL_FOOT', 'HR_FOOT']),
}


def median_us(function, repeat: int = 2000, rounds: int = 5) -> float:
    """
    Time of one call [us]: the lowest of `rounds` medians, each over repeat / rounds calls.

    On a noisy machine other work only ever adds time, so the quietest round is the figure.
    """
    for _ in range(50):
        function()
    samples = np.empty(max(repeat // rounds, 1))
    medians = []
    for _ in range(rounds):
        for i in range(len(samples)):
            started = time.perf_counter()
            function()
            samples[i] = time.perf_counter() - started
        medians.append(np.median(samples))
    return float(min(medians) * 1e6)


def interleaved_us(functions: list, repeat: int = 2700, rounds: int = 9) -> list:
    """
    Time of one call of each function [us], their rounds interleaved: the lowest round medians.

    A floor and what is measured against it then share the machine's quiet and noisy spells.
    """
    for function in functions:
        for _ in range(50):
            function()
    samples = np.empty(max(repeat // rounds, 1))
    medians = [[] for _ in functions]
    for _ in range(rounds):
        for function, kept in zip(functions, medians):
            for i in range(len(samples)):
                started = time.perf_counter()
                function()
                samples[i] = time.perf_counter() - started
            kept.append(np.median(samples))
    return [float(min(kept) * 1e6) for kept in medians]


def inputs(model, seed=1):
    q, v = random_state(model, np.random.default_rng(seed))
    names, positions, velocities = joint_values(model, q, v)
    return q, v, names, np.array(positions), np.array(velocities)


def floor(model, q, v, contacts):
    """Return the floor: raw Pinocchio for the same FK and contact Jacobians (times v)."""
    pin_model, data = model.pin_model, model.pin_model.createData()
    ids = [model.frame_id(c) for c in contacts]
    frame = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED

    def run():
        pin.forwardKinematics(pin_model, data, q, v)
        pin.updateFramePlacements(pin_model, data)
        pin.computeJointJacobians(pin_model, data)
        for i in ids:
            pin.getFrameJacobian(pin_model, data, i, frame) @ v
    return run


def contacts_floor(model, q, v, contacts):
    """Return the contact-detection floor: the same FK and Jacobians, plus the RNEA term."""
    pin_model, data = model.pin_model, model.pin_model.createData()
    kinematics = floor(model, q, v, contacts)

    def run():
        kinematics()
        pin.nonLinearEffects(pin_model, data, q, v)
    return run


def efforts_of(model, q, v, names, contacts) -> list:
    """Joint efforts of the robot standing on `contacts`, half its weight on each, by name."""
    pin_model, data = model.pin_model, model.pin_model.createData()
    tau = pin.rnea(pin_model, data, q, v, np.zeros(model.nv))
    weight = pin.computeTotalMass(pin_model) * 9.81
    for contact in contacts:
        jacobian = pin.computeFrameJacobian(pin_model, data, q, model.frame_id(contact),
                                            pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        tau -= jacobian[:3].T @ np.array([0.0, 0.0, weight / len(contacts)])
    return [float(tau[model.joint_slots[name].idx_v]) for name in names]


CONTACT_DETECTION = {'contact_detection': 'effort', 'publish_leg_odometry': True,
                     'contact_model': 'surface'}
"""The contact-detection row's settings: stance from efforts, and leg odometry (Talos stands on
flat soles: surface contacts)."""


def standing_inputs(model, contacts, seed=1):
    """Draw a random state whose legs keep the contact soles still, as stance feet are."""
    q, v = random_state(model, np.random.default_rng(seed))
    data = model.pin_model.createData()
    for contact in contacts:
        jacobian = pin.computeFrameJacobian(model.pin_model, data, q, model.frame_id(contact),
                                            pin.ReferenceFrame.LOCAL)
        leg = 6 + np.flatnonzero(np.abs(jacobian[:, 6:]).sum(axis=0) > 1e-12)
        others = np.setdiff1d(np.arange(model.nv), leg)
        v[leg] = np.linalg.lstsq(jacobian[:, leg], -jacobian[:, others] @ v[others],
                                 rcond=None)[0]
    names, positions, velocities = joint_values(model, q, v)
    return q, v, names, np.array(positions), np.array(velocities)


CONTROLLER_OUTPUTS = {'task_frames': ['gripper_left_base_link', 'gripper_right_base_link'],
                      'publish_drift': True, 'publish_momentum': True, 'markers_rate': 30.0}
"""The controller row's settings: two task frames, drift, angular momentum, markers at 30 Hz."""


def controller_floor(model, q, v, contacts, tasks):
    """Return the controller floor: FK, the Jacobians and their drift, the centroidal momentum."""
    pin_model, data = model.pin_model, model.pin_model.createData()
    zero = np.zeros(model.nv)
    ids = [model.frame_id(c) for c in (*contacts, *tasks)]
    frame = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED

    def run():
        pin.forwardKinematics(pin_model, data, q, v, zero)
        pin.updateFramePlacements(pin_model, data)
        pin.computeJointJacobians(pin_model, data)
        for i in ids:
            pin.getFrameJacobian(pin_model, data, i, frame) @ v
            pin.getFrameClassicalAcceleration(pin_model, data, i, frame)
        pin.computeCentroidalMomentum(pin_model, data, q, v)
    return run


def controller_row() -> dict:
    """
    Time the node on Talos with two task frames, drift, momentum and markers, against its floor.

    The floor is timed interleaved with the node.
    """
    path, _, contacts = ROBOTS['talos']
    model = RobotModel.from_file(robot_urdf(path))
    q, v, names, positions, velocities = inputs(model)
    node, _, floor = node_us(robot_urdf(path), q, v, names, positions, velocities, contacts[:2],
                             2_000, CONTROLLER_OUTPUTS, (), controller_floor(
                                 model, q, v, contacts[:2], CONTROLLER_OUTPUTS['task_frames']))
    return {'floor_us': floor, 'node_us': node, 'node/floor': node / floor}


REFUSED_DESCRIPTIONS = {
    'oversized (11 MiB)': '<robot name="big"><link name="a"/>' + ' ' * (11 << 20) + '</robot>',
    'entities': '<?xml version="1.0"?><!DOCTYPE r [<!ENTITY a "x"><!ENTITY b "&a;&a;">]>'
                '<robot name="bomb"><link name="&b;"/></robot>',
}
"""Descriptions a node must refuse quickly while it keeps its model (the tests check they are
refused; how long it takes is measured here)."""


def refusal_row() -> dict:
    """Seconds the pipeline takes to refuse each bad description, the model kept."""
    import logging
    from wbk_ros.pipeline.config.parameters import config_from_values
    from wbk_ros.pipeline.ingest.logs import ThrottledLog
    from wbk_ros.pipeline.ingest.processor import InputProcessor
    from support.recording_sink import RecordingSink
    processor = InputProcessor(config_from_values({}), RecordingSink(), lambda: 0,
                               ThrottledLog(logging.getLogger('bench')))
    processor.use_model(RobotModel.from_file(robot_urdf(ROBOTS['talos'][0])))
    seconds = {}
    for name, text in REFUSED_DESCRIPTIONS.items():
        started = time.perf_counter()
        processor.on_description(text)
        seconds[name] = time.perf_counter() - started
        assert processor.model.name == 'talos'
    return seconds


def core_update(model, q, v, names, positions, velocities, contacts):
    """Return the core update from a JointState as rclpy delivers it (base from odometry once)."""
    state = RobotState(model)
    kinematics = WholeBodyKinematics(model, contact_frames=contacts)
    state.set_base(q[:3].tolist(), q[3:7].tolist(), v[:3].tolist(), v[3:6].tolist())
    msg = joint_state(names, positions, velocities)

    def run():
        state.set_joints(msg.name, msg.position, msg.velocity)
        k = kinematics.update(state.q, state.v)
        k.link_poses()
        k.contact_residual()
    return run


def seed_us(model, q, v, contacts, tree) -> tuple:
    """Time the lesson's recursion for all poses and contact Jacobians, once checked equal."""
    base = pin.XYZQUATToSE3(q[:7])
    angles = {name: q[slot.idx_q] for name, slot in model.joint_slots.items()}
    column_of = {name: slot.idx_v for name, slot in model.joint_slots.items()}
    k = WholeBodyKinematics(model, contact_frames=contacts).update(q, v)

    def run():
        pose = tree.world(base.rotation, base.translation, angles)
        return [tree.jacobian(c, pose, base.rotation, base.translation, column_of, model.nv)
                for c in contacts]
    for contact, jacobian in zip(contacts, run()):
        assert np.allclose(jacobian, k.frame_jacobian(contact)), 'seed disagrees with the core'
    return median_us(run, repeat=30)


def node_us(model_path, q, v, names, positions, velocities, contacts, updates: int,
            parameters: dict = None, efforts: list = (), floor=None) -> tuple:
    """
    Node update per call of the JointState callback, and RSS growth over many updates.

    With a `floor` function, the floor is timed interleaved with the node and returned third.
    """
    import rclpy
    from rclpy.serialization import serialize_message
    from rclpy.parameter import Parameter
    from wbk_ros.node import WbkNode
    rclpy.init()
    node = WbkNode(parameter_overrides=[
        Parameter('urdf_path', value=str(model_path)), Parameter('contact_frames', value=contacts),
        *(Parameter(name, value=value) for name, value in (parameters or {}).items())])
    callbacks = {s.topic_name: s.callback for s in node.subscriptions}
    on_joint_state = callbacks['/joint_states']
    callbacks['/odom'](serialize_message(odometry(q[:7], v[:6], 'base_link')))
    message = joint_state(names, positions, velocities)
    message.effort = list(efforts)
    msg = serialize_message(message)
    if floor is None:
        per_update = median_us(lambda: on_joint_state(msg))
    else:
        per_update, floor = interleaved_us([lambda: on_joint_state(msg), floor])
    for _ in range(1000):
        on_joint_state(msg)
    rss_start = rss_mb()
    for _ in range(updates):
        on_joint_state(msg)
    growth = rss_mb() - rss_start
    node.destroy_node()
    rclpy.shutdown()
    return (per_update, growth) if floor is None else (per_update, growth, floor)


def node_residual_norms(model, q, v, contacts) -> list:
    """Return |J_c v| of each contact at (q, v): the standing inputs keep them at zero."""
    k = WholeBodyKinematics(model, contact_frames=contacts, contact_model='surface').update(q, v)
    return np.linalg.norm(k.contact_residual().reshape(len(contacts), -1), axis=1).tolist()


def contacts_row() -> dict:
    """
    Time the node on Talos with stance from efforts and leg odometry, against its own floor.

    The floor is timed interleaved with the node.
    """
    path, _, contacts = ROBOTS['talos']
    model = RobotModel.from_file(robot_urdf(path))
    q, v, names, positions, velocities = standing_inputs(model, contacts[:2])
    efforts = efforts_of(model, q, v, names, contacts[:2])
    node, _, floor = node_us(robot_urdf(path), q, v, names, positions, velocities, contacts[:2],
                             2_000, CONTACT_DETECTION, efforts,
                             contacts_floor(model, q, v, contacts[:2]))
    assert all(n < 1e-9 for n in node_residual_norms(model, q, v, contacts[:2]))
    return {'floor_us': floor, 'node_us': node, 'node/floor': node / floor}


def rss_mb() -> float:
    with open('/proc/self/statm') as statm:
        return int(statm.read().split()[1]) * resource.getpagesize() / 2**20


def random_tree(links: int, rng) -> str:
    body = ['<robot name="tree">', '<link name="l0"/>']
    for i in range(1, links):
        parent = int(rng.integers(0, i))
        axis = ' '.join(str(a) for a in np.eye(3)[i % 3].astype(int))
        body.append(f'<link name="l{i}"/><joint name="j{i}" type="revolute"><parent link='
                    f'"l{parent}"/><child link="l{i}"/><origin xyz="0.05 0 0.02"/>'
                    f'<axis xyz="{axis}"/><limit lower="-1" upper="1" effort="1" velocity="1"/>'
                    '</joint>')
    return '\n'.join(body + ['</robot>'])


SCALING_LINKS = (10, 30, 100, 300, 600)
DATA_BYTES_PER_LINK_CUBED = 64
"""Pinocchio's Data holds about eight nv x nv float64 blocks per joint: 13.7 GB at 600 links."""


def scaling(rng) -> dict:
    """Core us per link for random trees; a tree whose Data would not fit in memory is skipped."""
    result = {}
    for links in SCALING_LINKS:
        needed, available = DATA_BYTES_PER_LINK_CUBED * links ** 3, available_bytes()
        if needed > available:
            print(f"scaling: {links} links skipped: Pinocchio's Data would take about "
                  f'{needed / 1e9:.0f} GB, {available / 1e9:.1f} GB are available')
            continue
        model = RobotModel.from_xml(random_tree(links, rng))
        q, v, names, positions, velocities = inputs(model)
        leaves = [model.link_names[-1], model.link_names[-2]]
        per_update = median_us(core_update(model, q, v, names, positions, velocities, leaves))
        result[links] = per_update / links
    return result


def available_bytes() -> int:
    """Memory the kernel can hand out without swapping [bytes] (MemAvailable)."""
    with open('/proc/meminfo') as meminfo:
        for line in meminfo:
            if line.startswith('MemAvailable:'):
                return int(line.split()[1]) * 1024
    return 0


def peak_rss_gb() -> float:
    """Highest resident memory of this process so far [GB]."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024 / 1e9


END_TO_END_SECONDS = 10.0
DEFAULT_ROUNDS = 2
"""Rounds of relay and node under the default executor, interleaved, so that a noisy spell of
the machine does not fall on one of them alone."""


def end_to_end_stage(seconds: float = END_TO_END_SECONDS) -> dict:
    """
    Stage 5 on Talos, 2 contacts: node and relay under both executors, the raw relay once.

    The node runs as many rounds as the output relay, each beside one: the lowest of three
    against the lowest of three.

    The contact-detection setting runs beside the default one, against a relay of the same
    joint states (efforts included) of a state whose soles stand still.
    """
    from wbk_ros.node.executors import DEFAULT_EXECUTOR
    path, _, contacts = ROBOTS['talos']
    model = RobotModel.from_file(robot_urdf(path))
    default = inputs(model)
    standing = standing_inputs(model, contacts[:2])
    efforts = efforts_of(model, *standing[:3], contacts[:2])
    runs = [(kind, DEFAULT_EXECUTOR, '') for kind in ('relay', 'node', 'output relay')
            ] * DEFAULT_ROUNDS
    runs += [(kind, DEFAULT_EXECUTOR, '') for kind in ('raw relay', 'node', 'output relay')]
    runs += [(kind, 'single', '') for kind in ('relay', 'node') if DEFAULT_EXECUTOR != 'single']
    runs += [(kind, DEFAULT_EXECUTOR, ' effort') for kind in ('relay', 'node')]
    rounds: dict = {}
    for kind, executor, setting in runs:
        q, v, names, positions, velocities = standing if setting else default
        driver_inputs = (list(names), positions.tolist(), velocities.tolist(),
                         odometry(q[:7], v[:6], 'base_link'), efforts if setting else [])
        name = f'{kind} {executor}{setting}'
        kept = rounds.setdefault(name, [])
        kept.append(end_to_end.run(
            kind, executor, driver_inputs, robot_urdf(path), contacts[:2],
            len(model.link_names), seconds, CONTACT_DETECTION if setting else {},
            capture=name == f'node {DEFAULT_EXECUTOR}' and not kept))
    return {name: over_rounds(runs) for name, runs in rounds.items()}


def transport_stage(robot: str, rounds: int = DEFAULT_ROUNDS,
                    seconds: float = END_TO_END_SECONDS) -> dict:
    """Run the node (default outputs) and the bare transport of its own outputs, interleaved."""
    from wbk_ros.node.executors import DEFAULT_EXECUTOR
    path, _, contacts = ROBOTS[robot]
    model = RobotModel.from_file(robot_urdf(path))
    q, v, names, positions, velocities = inputs(model)
    driver_inputs = (list(names), positions.tolist(), velocities.tolist(),
                     odometry(q[:7], v[:6], 'base_link'), [])
    chosen = contacts[:2] if robot == 'talos' else contacts
    kept: dict = {}
    for kind in ('node', 'output relay') * rounds:
        name = f'{kind} {DEFAULT_EXECUTOR} {robot} {len(chosen)}c'
        first = name not in kept
        kept.setdefault(name, []).append(end_to_end.run(
            kind, DEFAULT_EXECUTOR, driver_inputs, robot_urdf(path), chosen,
            len(model.link_names), seconds, capture=kind == 'node' and first))
    return {name: over_rounds(runs) for name, runs in kept.items()}


def over_rounds(rounds: list) -> dict:
    """
    Return one row from rounds of the same run.

    Latencies and CPU are the lowest, as other load only adds to them; the rate is the lowest
    and the messages sent and lost are the totals, so no loss is hidden.
    """
    row = {key: min(r[key] for r in rounds) for key in ('p50_us', 'p99_us', 'cpu_percent',
                                                        'rate_hz')}
    row.update({key: sum(r[key] for r in rounds) for key in ('sent', 'lost')})
    return {**row, 'rounds': rounds}


def print_end_to_end(result: dict, seconds: float = END_TO_END_SECONDS) -> None:
    counts = ', '.join(f'{name} x{len(row["rounds"])}' for name, row in result.items())
    print(f'end to end, rounds of {seconds:g} s ({counts}): lowest p50, p99, CPU and '
          'rate; lost summed')
    print(f'{"end to end, 1 kHz":<18}{"p50 us":>9}{"p99 us":>9}{"rate Hz":>9}{"lost":>6}'
          f'{"CPU %":>7}{"p50/relay":>11}{"CPU/relay":>11}')
    for name, row in result.items():
        relay = result.get('relay ' + name.split(' ', 1)[-1].replace('relay ', ''),
                           result.get(name.replace('node ', 'output relay '), row))
        print(f'{name:<18}{row["p50_us"]:>9.0f}{row["p99_us"]:>9.0f}{row["rate_hz"]:>9.1f}'
              f'{row["lost"]:>6}{row["cpu_percent"]:>7.1f}'
              f'{row["p50_us"] / relay["p50_us"]:>11.2f}'
              f'{row["cpu_percent"] / relay["cpu_percent"]:>11.2f}')
    for name, raw in result.items():
        if name.startswith('raw relay '):
            node = result['node ' + name.split()[-1]]
            print(f'node {name.split()[-1]} against the raw relay (bare transport): '
                  f'p50 {node["p50_us"] / raw["p50_us"]:.2f}x, '
                  f'CPU {node["cpu_percent"] / raw["cpu_percent"]:.2f}x')
        if name.startswith('output relay '):
            setting = name[len('output relay '):]
            node = result['node ' + setting]
            print(f'node {setting} against the bare transport of its own outputs '
                  f'(output relay): p50 {node["p50_us"] / raw["p50_us"]:.2f}x, '
                  f'CPU {node["cpu_percent"] / raw["cpu_percent"]:.2f}x')


def main() -> int:
    rng = np.random.default_rng(0)
    rows, report = [], {'machine': os.uname().machine, 'cores': os.cpu_count()}
    for robot, (path, _, all_contacts) in ROBOTS.items():
        model = RobotModel.from_file(robot_urdf(path))
        tree = Tree(robot_urdf(path).read_text())
        for count in (2, 4):
            contacts = all_contacts[:count]
            q, v, names, positions, velocities = inputs(model)
            run_floor = floor(model, q, v, contacts)
            core_floor, core = interleaved_us([run_floor, core_update(
                model, q, v, names, positions, velocities, contacts)])
            seed = seed_us(model, q, v, contacts, tree)
            node, growth, node_floor = node_us(
                robot_urdf(path), q, v, names, positions, velocities, contacts,
                updates=100_000 if robot == 'talos' and count == 2 else 2_000, floor=run_floor)
            entry = {'floor_us': min(core_floor, node_floor), 'core_us': core, 'node_us': node,
                     'seed_us': seed, 'core/floor': core / core_floor,
                     'node/floor': node / node_floor, 'seed/core': seed / core}
            if robot == 'talos' and count == 2:
                entry['rss_growth_mb_100k'] = growth
            report[f'{robot} {count} contacts'] = entry
            rows.append((f'{robot} {count}c', entry))
    report['talos 2 contacts, effort + leg odometry'] = contacts_row()
    report['talos 2 contacts, 2 task frames, drift, momentum, markers'] = controller_row()
    report['description refused [s]'] = refusal_row()
    report['end_to_end'] = {**end_to_end_stage(), **transport_stage('solo12')}
    report['offline'] = offline.run(OFFLINE_SECONDS)
    report['fleet'] = fleet_batch.run()
    report['libraries'] = libraries.run()
    report['estimation'] = estimation.estimation_stage()
    report['scaling_us_per_link'] = scaling(rng)
    report['scaling_peak_rss_gb'] = peak_rss_gb()
    print(f'{"case":<12}{"floor us":>10}{"core us":>10}{"core/fl":>9}{"node us":>10}'
          f'{"node/fl":>9}{"seed us":>10}{"seed/core":>11}')
    for name, e in rows:
        print(f'{name:<12}{e["floor_us"]:>10.1f}{e["core_us"]:>10.1f}{e["core/floor"]:>9.2f}'
              f'{e["node_us"]:>10.1f}{e["node/floor"]:>9.2f}{e["seed_us"]:>10.0f}'
              f'{e["seed/core"]:>11.0f}')
    per_link = report['scaling_us_per_link']
    ratio = f'{per_link[600] / per_link[100]:.2f}' if 600 in per_link else 'not measured'
    print('scaling, core us per link: ' + '  '.join(f'{k}: {v:.2f}' for k, v in per_link.items())
          + f'   600/100 = {ratio}   peak RSS {report["scaling_peak_rss_gb"]:.1f} GB '
          "(Pinocchio's Data grows as links^3)")
    row = report['talos 2 contacts, effort + leg odometry']
    print(f'talos 2c, contact_detection effort + leg odometry: floor (FK, Jacobians, RNEA) '
          f'{row["floor_us"]:.1f} us, node {row["node_us"]:.1f} us, '
          f'node/floor {row["node/floor"]:.2f}')
    row = report['talos 2 contacts, 2 task frames, drift, momentum, markers']
    print(f'talos 2c, 2 task frames + drift + momentum + markers 30 Hz: floor (FK, Jacobians '
          f'and their drift, momentum) {row["floor_us"]:.1f} us, node {row["node_us"]:.1f} us, '
          f'node/floor {row["node/floor"]:.2f}')
    print('descriptions refused, model kept: ' + ', '.join(
        f'{name} {value:.3f} s' for name, value in report['description refused [s]'].items()))
    print_end_to_end(report['end_to_end'])
    offline.print_result(report['offline'])
    fleet_batch.print_result(report['fleet'])
    libraries.print_result(report['libraries'])
    estimation.print_stage(report['estimation'])
    print(f'node RSS growth over 100k updates (talos, 2 contacts): '
          f'{report["talos 2 contacts"]["rss_growth_mb_100k"]:.2f} MB')
    out = HERE / 'results' / 'bench.json'
    out.parent.mkdir(exist_ok=True)
    out.write_text(json.dumps(report, indent=2))
    print(f'written {out}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
