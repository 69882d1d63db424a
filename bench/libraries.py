# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
Library stages: what wbk_ros writes itself, timed against the libraries that do the same job.

- MCAP writer: wbk_bag's `BagWriter` (rosbags' Writer with its own MCAP message records) against
  rosbags' plain `Writer`, writing the same messages; the files are compared byte for byte.
- CDR: the node's output written into its kept serialization (`SerializedMessage`) against
  rclpy's `serialize_message` and rosbags' `serialize_cdr` of the same PoseArray; a JointState
  read by `JointStateReader` against rclpy's and rosbags' deserialization.
Each pair is timed interleaved in the same run; figures are medians of rounds.
"""

from pathlib import Path
import sys
import tempfile
import time

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / 'test'))

UPDATES = 3000
"""Updates written per writer round: ten messages each, the sizes of a humanoid's outputs."""
SIZES = (3424, 404, 272, 172, 172, 148, 116, 116, 84, 60)
"""Bytes of one update's messages (link poses first, then twists, residuals, diagnostics)."""


def _write(writer_class, path: Path, payloads: list) -> float:
    from rosbags.rosbag2 import StoragePlugin
    started = time.perf_counter()
    writer = writer_class(path, version=writer_class.VERSION_LATEST,
                          storage_plugin=StoragePlugin.MCAP)
    writer.open()
    connections = [writer.add_connection(f'/wbk/output_{i}', 'std_msgs/msg/String',
                                         typestore=_typestore()) for i in range(len(SIZES))]
    log_ns = 1_000_000_000
    for update in range(UPDATES):
        log_ns += 1_000_000
        for connection, data in zip(connections, payloads[update % len(payloads)]):
            writer.write(connection, log_ns, data)
    writer.close()
    return time.perf_counter() - started


def _typestore():
    from rosbags.typesys import get_typestore, Stores
    return get_typestore(Stores.ROS2_JAZZY)


def mcap_writer_stage(rounds: int = 3) -> dict:
    """Time per message written by BagWriter and by rosbags' Writer; tell if the bytes match."""
    from rosbags.rosbag2 import Writer
    from wbk_ros.bag.output.mcap_storage import BagWriter
    rng = np.random.default_rng(0)
    payloads = [[rng.bytes(size) for size in SIZES] for _ in range(16)]
    times = {'BagWriter': [], 'rosbags Writer': []}
    with tempfile.TemporaryDirectory() as folder:
        for index in range(rounds):
            for name, kind in (('BagWriter', BagWriter), ('rosbags Writer', Writer)):
                out = Path(folder) / kind.__module__ / str(index) / 'outputs'
                out.parent.mkdir(parents=True)
                times[name].append(_write(kind, out, payloads))
        files = {kind.__module__: [(Path(folder) / kind.__module__ / str(index) / 'outputs'
                                    / 'outputs.mcap').read_bytes() for index in range(rounds)]
                 for kind in (BagWriter, Writer)}
        same = files[BagWriter.__module__] == files[Writer.__module__]
    messages = UPDATES * len(SIZES)
    result = {name: float(np.median(values)) / messages * 1e6 for name, values in times.items()}
    result['rosbags/BagWriter'] = result['rosbags Writer'] / result['BagWriter']
    result['same bytes'] = same
    return result


def _interleaved_us(functions: dict, repeat: int = 2000, rounds: int = 7) -> dict:
    samples = {name: [] for name in functions}
    for _ in range(rounds):
        for name, function in functions.items():
            started = time.perf_counter()
            for _ in range(repeat):
                function()
            samples[name].append((time.perf_counter() - started) / repeat * 1e6)
    return {name: float(np.median(values)) for name, values in samples.items()}


def cdr_stage() -> dict:
    """Microseconds to write a Talos PoseArray and to read a Talos JointState, three ways."""
    from geometry_msgs.msg import Pose, PoseArray
    from rclpy.serialization import deserialize_message, serialize_message
    from sensor_msgs.msg import JointState
    from support.robots import robot_urdf, TALOS
    from wbk_ros.core import RobotModel, WholeBodyKinematics
    from wbk_ros.wire.inputs import JointStateReader
    from wbk_ros.wire.templates import SerializedMessage

    model = RobotModel.from_file(robot_urdf(TALOS))
    k = WholeBodyKinematics(model).update(model.neutral())
    poses = np.array(k.link_poses())
    count = len(poses)
    typestore = _typestore()
    RosbagsPoseArray = typestore.types['geometry_msgs/msg/PoseArray']
    RosbagsPose = typestore.types['geometry_msgs/msg/Pose']
    Point = typestore.types['geometry_msgs/msg/Point']
    Quaternion = typestore.types['geometry_msgs/msg/Quaternion']
    Header = typestore.types['std_msgs/msg/Header']
    Time = typestore.types['builtin_interfaces/msg/Time']

    def fill(msg, values):
        msg.poses = [Pose() for _ in range(len(values))]
        for pose, row in zip(msg.poses, values):
            (pose.position.x, pose.position.y, pose.position.z, pose.orientation.x,
             pose.orientation.y, pose.orientation.z, pose.orientation.w) = row.tolist()

    def prototype():
        msg = PoseArray()
        msg.header.frame_id = 'odom'
        return msg
    kept = SerializedMessage(prototype(), fill, (count, 7))

    def ours():
        kept.stamp(12, 345)
        kept.values[:] = poses
        return kept.buffer

    def rclpy_write():
        msg = prototype()
        msg.header.stamp.sec, msg.header.stamp.nanosec = 12, 345
        fill(msg, poses)
        return serialize_message(msg)

    def rosbags_write():
        msg = RosbagsPoseArray(Header(Time(12, 345), 'odom'), [
            RosbagsPose(Point(*row[:3]), Quaternion(*row[3:])) for row in poses.tolist()])
        return typestore.serialize_cdr(msg, 'geometry_msgs/msg/PoseArray')

    read_back = [deserialize_message(bytes(write()), PoseArray)
                 for write in (ours, rclpy_write, rosbags_write)]
    assert read_back[0] == read_back[1] == read_back[2], 'the three writes differ'

    names = list(model.joint_names)
    positions = np.linspace(-1, 1, len(names))
    data = typestore.serialize_cdr(typestore.types['sensor_msgs/msg/JointState'](
        Header(Time(12, 0), ''), names, positions, positions[::-1].copy(), np.zeros(0)),
        'sensor_msgs/msg/JointState').tobytes()
    reader = JointStateReader()
    expected = list(deserialize_message(data, JointState).position)
    assert list(reader.read(data).positions) == expected
    written = _interleaved_us({'SerializedMessage': ours, 'rclpy serialize': rclpy_write,
                               'rosbags serialize_cdr': rosbags_write})
    read = _interleaved_us({
        'JointStateReader': lambda: reader.read(data),
        'rclpy deserialize': lambda: deserialize_message(data, JointState),
        'rosbags deserialize_cdr': lambda: typestore.deserialize_cdr(
            data, 'sensor_msgs/msg/JointState')})
    return {'poses': count, 'joints': len(names), 'write PoseArray us': written,
            'read JointState us': read}


def run() -> dict:
    """Both stages."""
    return {'mcap_writer': mcap_writer_stage(), 'cdr': cdr_stage()}


def print_result(result: dict) -> None:
    """Print the stages' rows."""
    writer = result['mcap_writer']
    print(f'MCAP writer, us per message: BagWriter {writer["BagWriter"]:.2f}, rosbags Writer '
          f'{writer["rosbags Writer"]:.2f} ({writer["rosbags/BagWriter"]:.2f}x), same bytes: '
          f'{writer["same bytes"]}')
    cdr = result['cdr']
    for what, key in ((f'write PoseArray of {cdr["poses"]} poses', 'write PoseArray us'),
                      (f'read JointState of {cdr["joints"]} joints', 'read JointState us')):
        row = cdr[key]
        first = next(iter(row.values()))
        print(f'CDR {what}, us: ' + ', '.join(
            f'{name} {value:.1f} ({value / first:.1f}x)' for name, value in row.items()))


if __name__ == '__main__':
    stages = run()
    print_result(stages)
