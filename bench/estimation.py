# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
The estimation stage: the base from the IMU and the legs, judged as estimators are compared.

Two robots, each for SECONDS of motion with a MEMS IMU (white noise, turn-on bias, bias walk:
wbk_ros.demo.imu) and joint positions alone (1 mrad encoder noise, velocities differenced): the
demo humanoid walking a circle, solo12 trotting one (wbk_ros.demo.trot). Figures: drift of the
horizontal position as % of the distance travelled, yaw drift [deg/min], base velocity RMS
[m/s], and the share of updates whose error lies inside the reported 99 % ellipsoid, for
~/odometry's velocity and ~/leg_odometry's. Accuracy runs through InputProcessor, the pipeline
wbk_node and wbk_bag share. Cost: us per propagation and per correction, and wbk_node's CPU at
1 kHz joint states + 1 kHz IMU against the same node fed odometry instead (the lowest of two
interleaved rounds each, as the end-to-end stage keeps its lowest).

    python bench/estimation.py [seconds]
"""

import logging
import os
from pathlib import Path
import signal
import subprocess
import sys
import time
import timeit

from builtin_interfaces.msg import Time
from geometry_msgs.msg import TwistWithCovarianceStamped, WrenchStamped
from nav_msgs.msg import Odometry
import numpy as np
import pinocchio as pin
import rclpy
from rclpy.context import Context
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import Imu, JointState

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / 'test'))
os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
os.environ.setdefault('ROS_DOMAIN_ID', str(os.getpid() % 90 + 5))

from end_to_end import cpu_seconds  # noqa: E402, I100 (after the sys.path set-up)
from support.recording_sink import RecordingSink  # noqa: E402
from support.robots import DEMO_URDF, robot_urdf, SOLO12  # noqa: E402
from wbk_ros.core import RobotModel  # noqa: E402
from wbk_ros.demo.imu import SimulatedImu  # noqa: E402
from wbk_ros.demo.motion import DemoMotion, MotionOptions  # noqa: E402
from wbk_ros.demo.trot import FEET, TrotGait  # noqa: E402
from wbk_ros.estimation.invariant_ekf import ContactInvariantEKF  # noqa: E402
from wbk_ros.estimation.trajectory_error import (  # noqa: E402
    position_error, start_alignment, yaw_error)
from wbk_ros.pipeline.config.parameters import config_from_values  # noqa: E402
from wbk_ros.pipeline.ingest.logs import ThrottledLog  # noqa: E402
from wbk_ros.pipeline.ingest.processor import InputProcessor  # noqa: E402

SECONDS = 120.0
"""Length of each robot's run [s]."""
RATE = 400.0
"""Joint states and IMU samples per second in the accuracy runs."""
POSITION_NOISE = 1e-3
"""Encoder noise [rad] on the joint positions."""
CHI_SQUARE_3_99 = 11.345
TARGETS = {'drift_percent': 1.0, 'coverage': 0.95, 'cpu_ratio': 1.3}
CPU_SECONDS, CPU_RATE, CPU_ROUNDS = 8.0, 1000.0, 2
"""Each node's CPU is the lowest of CPU_ROUNDS interleaved rounds: other load only adds to it."""
HUMANOID = {'contact_frames': ['l_sole', 'r_sole'], 'contact_detection': 'wrench'}
QUADRUPED = {'contact_frames': list(FEET), 'contact_detection': 'wrench'}


def stamp_of(seconds: float) -> Time:
    nanoseconds = int(round(seconds * 1e9))
    return Time(sec=nanoseconds // 1_000_000_000, nanosec=nanoseconds % 1_000_000_000)


class TrotMessages:
    """The trot's messages at each instant: IMU on base_link, foot wrenches, joint positions."""

    def __init__(self, model: RobotModel, seed: int = 0, odometry: bool = False):
        self.gait = TrotGait(model)
        self.imu = SimulatedImu(self._truth, seed=seed)
        self._rng = np.random.default_rng(seed + 1)
        self.odometry = odometry
        self._sample = None

    def _truth(self, t: float) -> tuple:
        return self._sample.gyro, self._sample.specific_force

    def messages(self, t: float, stamp: Time) -> list:
        """(topic, message) of the instant t, in publishing order; `last` is its truth."""
        sample = self.last = self._sample = self.gait.sample(t)
        out = []
        if self.odometry:
            odom = Odometry(child_frame_id='base_link')
            odom.header.frame_id, odom.header.stamp = 'odom', stamp
            pose, twist = odom.pose.pose, odom.twist.twist
            (pose.position.x, pose.position.y, pose.position.z, pose.orientation.x,
             pose.orientation.y, pose.orientation.z, pose.orientation.w) = \
                sample.base_pose.tolist()
            (twist.linear.x, twist.linear.y, twist.linear.z, twist.angular.x,
             twist.angular.y, twist.angular.z) = sample.base_twist.tolist()
            out.append(('odom', odom))
        else:
            measured = self.imu.sample(t)
            imu = Imu()
            imu.header.frame_id, imu.header.stamp = 'base_link', stamp
            imu.orientation_covariance[0] = -1.0
            (imu.angular_velocity.x, imu.angular_velocity.y,
             imu.angular_velocity.z) = measured.angular_velocity.tolist()
            (imu.linear_acceleration.x, imu.linear_acceleration.y,
             imu.linear_acceleration.z) = measured.linear_acceleration.tolist()
            out.append(('imu', imu))
        load = self.gait.weight / max(sum(sample.stance), 1)
        for foot, standing, rotation in zip(FEET, sample.stance, sample.foot_rotations):
            wrench = WrenchStamped()
            wrench.header.frame_id, wrench.header.stamp = foot, stamp
            force = rotation.T.dot((0.0, 0.0, load if standing else 0.0))
            wrench.wrench.force.x, wrench.wrench.force.y, wrench.wrench.force.z = force.tolist()
            out.append((f'contacts/{foot}/wrench', wrench))
        positions = sample.joint_positions + self._rng.normal(scale=POSITION_NOISE,
                                                              size=len(sample.joint_positions))
        joints = JointState(name=list(self.gait.joint_names), position=positions.tolist())
        joints.header.stamp = stamp
        out.append(('joint_states', joints))
        return out


def humanoid_motion(odometry: bool = False) -> DemoMotion:
    return DemoMotion(RobotModel.from_file(DEMO_URDF), MotionOptions(
        walk=True, imu=not odometry, odometry=odometry, joint_velocities=False,
        position_noise=POSITION_NOISE, with_efforts=False))


def run_processor(model: RobotModel, motion, parameters: dict, seconds: float) -> tuple:
    """Feed `seconds` of the motion to an InputProcessor; return (sink, {stamp: truth})."""
    sink = RecordingSink()
    processor = InputProcessor(config_from_values({
        **parameters, 'base_source': 'imu', 'publish_leg_odometry': True, 'markers_rate': 0.0}),
        sink, lambda: 0, ThrottledLog(logging.getLogger('bench')))
    processor.use_model(model)
    routes = {'imu': processor.on_imu, 'joint_states': processor.on_joint_state}
    truth = {}
    for k in range(int(seconds * RATE)):
        t = k / RATE
        stamp = stamp_of(1.0 + t)
        for topic, msg in motion.messages(t, stamp):
            data = serialize_message(msg)
            if topic.startswith('contacts/'):
                processor.on_wrench(msg.header.frame_id, data)
            else:
                routes[topic](data)
        true = motion.last
        truth[(stamp.sec, stamp.nanosec)] = (true.base_pose.copy(), true.base_twist.copy())
    return sink, truth


def coverage(errors: list, covariances: list) -> float:
    """Share of 3-vector errors inside the 99 % ellipsoid of their covariances."""
    inside = [e.dot(np.linalg.solve(c, e)) <= CHI_SQUARE_3_99
              for e, c in zip(errors, covariances)]
    return float(np.mean(inside)) if inside else float('nan')


def judged(sink, truth: dict, seconds: float) -> dict:
    """Return the field's figures of one run: drift, yaw drift, velocity RMS, coverages."""
    estimates = [deserialize_message(d, Odometry) for d in sink.payloads('~/odometry')]
    stamps = [(m.header.stamp.sec, m.header.stamp.nanosec) for m in estimates]
    poses = [_pose(m) for m in estimates]
    align = start_alignment(pin.XYZQUATToSE3(truth[stamps[0]][0]), poses[0])
    path = np.array([truth[s][0][:3] for s in stamps])
    distance = float(np.sum(np.linalg.norm(np.diff(path[:, :2], axis=0), axis=1)))
    true_final = pin.XYZQUATToSE3(truth[stamps[-1]][0])
    error = position_error(align, poses[-1], true_final)
    yaw = yaw_error(align, poses[-1], true_final)
    skip = len(estimates) // 20
    velocity_errors = [_linear(m) - truth[s][1][:3]
                       for m, s in zip(estimates[skip:], stamps[skip:])]
    velocity_covariances = [np.array(m.twist.covariance).reshape(6, 6)[:3, :3]
                            for m in estimates[skip:]]
    legs = [deserialize_message(data, TwistWithCovarianceStamped)
            for data in sink.payloads('~/leg_odometry')][skip:]
    leg_errors = [_linear(m) - truth[(m.header.stamp.sec, m.header.stamp.nanosec)][1][:3]
                  for m in legs]
    leg_covariances = [np.array(m.twist.covariance).reshape(6, 6)[:3, :3] for m in legs]
    minutes = (len(estimates) / RATE) / 60.0
    return {'distance_m': distance,
            'drift_percent': 100.0 * float(np.linalg.norm(error[:2])) / distance,
            'yaw_drift_deg_per_min': abs(float(np.degrees(yaw))) / minutes,
            'velocity_rms': float(np.sqrt(np.mean(np.sum(np.square(velocity_errors), 1)))),
            'coverage': coverage(velocity_errors, velocity_covariances),
            'leg_coverage': coverage(leg_errors, leg_covariances),
            'leg_velocity_rms': float(np.sqrt(np.mean(np.sum(np.square(leg_errors), 1)))),
            'updates': len(estimates)}


def _pose(msg: Odometry) -> pin.SE3:
    p = msg.pose.pose
    return pin.XYZQUATToSE3(np.array((p.position.x, p.position.y, p.position.z,
                                      p.orientation.x, p.orientation.y, p.orientation.z,
                                      p.orientation.w)))


def _linear(msg) -> np.ndarray:
    linear = msg.twist.twist.linear
    return np.array((linear.x, linear.y, linear.z))


def step_costs() -> dict:
    """Time a propagation and a correction [us] of the filter with 2 and 4 stance contacts."""
    figures = {}
    rng = np.random.default_rng(0)
    for contacts in (2, 4):
        ekf = ContactInvariantEKF()
        ekf.start(np.eye(3), np.zeros(3))
        ids = tuple(range(contacts))
        positions = rng.normal(scale=0.3, size=(contacts, 3))
        covariances = np.repeat(1e-5 * np.eye(3)[None], contacts, axis=0)
        ekf.set_stance(ids, positions, covariances)
        gyro, accel = np.array((0.01, -0.02, 0.1)), np.array((0.1, 0.0, 9.8))
        figures[f'propagate_{contacts}_us'] = min(timeit.repeat(
            lambda: ekf.propagate(gyro, accel, 1e-3), number=2000, repeat=5)) / 2000 * 1e6
        figures[f'correct_{contacts}_us'] = min(timeit.repeat(
            lambda: ekf.correct(ids, positions, covariances), number=2000, repeat=5)) / 2000 * 1e6
    return figures


def node_cpu(serialized: list, imu: bool) -> float:
    """Return wbk_node's CPU share fed the trot at CPU_RATE: IMU or odometry, the same joints."""
    parameters = {**QUADRUPED, 'base_source': 'imu' if imu else 'odometry',
                  'markers_rate': 0.0}
    command = [str(Path(sys.executable).parent / 'wbk_node'), '--ros-args',
               '-p', f'urdf_path:={robot_urdf(SOLO12)}',
               *(argument for name, value in parameters.items()
                 for argument in ('-p', f'{name}:={_parameter(value)}'))]
    node = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    context = Context()
    rclpy.init(context=context)
    driver = rclpy.create_node('estimation_driver', context=context)
    kinds = {'imu': Imu, 'odom': Odometry, 'joint_states': JointState}
    publishers = {}
    try:
        for topic, _ in serialized[0]:
            publishers[topic] = driver.create_publisher(
                kinds.get(topic, WrenchStamped), topic, 100)
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline and not all(
                p.get_subscription_count() for p in publishers.values()):
            time.sleep(0.05)
        warm = int(1.5 * CPU_RATE)
        _publish(publishers, serialized[:warm])
        before, wall = cpu_seconds(node.pid), time.monotonic()
        _publish(publishers, serialized[warm:])
        return (cpu_seconds(node.pid) - before) / (time.monotonic() - wall)
    finally:
        node.send_signal(signal.SIGINT)
        node.wait(timeout=10)
        driver.destroy_node()
        rclpy.shutdown(context=context)


def _parameter(value) -> str:
    if isinstance(value, list):
        return '[' + ', '.join(value) + ']'
    return str(value).lower() if isinstance(value, bool) else str(value)


def _publish(publishers: dict, instants: list) -> None:
    start = time.monotonic() + 1.0 / CPU_RATE
    for i, messages in enumerate(instants):
        delay = start + i / CPU_RATE - time.monotonic()
        if delay > 0:
            time.sleep(delay)
        for topic, data in messages:
            publishers[topic].publish(data)


def trot_instants(model: RobotModel, imu: bool, seconds: float) -> list:
    """Return the trot at CPU_RATE as serialized (topic, bytes) per instant."""
    motion = TrotMessages(model, odometry=not imu)
    return [[(topic, serialize_message(msg)) for topic, msg in
             motion.messages(k / CPU_RATE, stamp_of(1.0 + k / CPU_RATE))]
            for k in range(int(seconds * CPU_RATE))]


def estimation_stage(seconds: float = SECONDS) -> dict:
    """Return every figure of the stage, by robot, with the cost."""
    solo12 = RobotModel.from_file(robot_urdf(SOLO12))
    report = {'seconds': seconds, 'rate_hz': RATE, 'targets': TARGETS}
    sink, truth = run_processor(RobotModel.from_file(DEMO_URDF), humanoid_motion(), HUMANOID,
                                seconds)
    report['humanoid'] = judged(sink, truth, seconds)
    sink, truth = run_processor(solo12, TrotMessages(solo12), QUADRUPED, seconds)
    report['quadruped'] = judged(sink, truth, seconds)
    report['cost'] = step_costs()
    total = CPU_SECONDS + 1.5
    fed = {imu: trot_instants(solo12, imu, total) for imu in (False, True)}
    rounds = [(imu, node_cpu(fed[imu], imu)) for _ in range(CPU_ROUNDS) for imu in (False, True)]
    odometry_cpu = min(cpu for imu, cpu in rounds if not imu)
    imu_cpu = min(cpu for imu, cpu in rounds if imu)
    report['cost'].update({'node_cpu_odometry_percent': 100 * odometry_cpu,
                           'node_cpu_imu_percent': 100 * imu_cpu,
                           'cpu_ratio': imu_cpu / odometry_cpu})
    return report


def print_stage(report: dict) -> None:
    """Print the stage's table, each figure beside its target."""
    print(f'estimation ({report["seconds"]:.0f} s each, {report["rate_hz"]:.0f} Hz, MEMS IMU, '
          f'joint positions only with {POSITION_NOISE * 1e3:.0f} mrad noise)')
    for robot in ('humanoid', 'quadruped'):
        r = report[robot]
        print(f'  {robot:9s} drift {r["drift_percent"]:.2f} % of {r["distance_m"]:.1f} m '
              f'(<= 1 %), yaw {r["yaw_drift_deg_per_min"]:.2f} deg/min, velocity RMS '
              f'{r["velocity_rms"]:.3f} m/s, 99 % ellipsoid holds {100 * r["coverage"]:.1f} % '
              f'(>= 95 %); leg odometry RMS {r["leg_velocity_rms"]:.3f} m/s, holds '
              f'{100 * r["leg_coverage"]:.1f} %')
    c = report['cost']
    print(f'  cost: propagate {c["propagate_4_us"]:.1f} us, correct {c["correct_2_us"]:.1f} us '
          f'(2 contacts) / {c["correct_4_us"]:.1f} us (4); node CPU at 1 kHz '
          f'{c["node_cpu_imu_percent"]:.1f} % on the IMU vs {c["node_cpu_odometry_percent"]:.1f}'
          f' % on odometry: {c["cpu_ratio"]:.2f}x (<= 1.3x)')


if __name__ == '__main__':
    print_stage(estimation_stage(float(sys.argv[1]) if len(sys.argv) > 1 else SECONDS))
