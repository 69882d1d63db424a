# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The bag tool's Sink: each output a connection of a rosbags writer, written at log time."""

from wbk_ros.pipeline.encode.outputs import Output, Sender

UNKNOWN_HASH = 'RIHS01_' + '0' * 64
"""The type hash of a copied message type rosbags' typestore does not know."""
BATCH = 4096
"""Messages held before they are written together, in order (about 4 MB for Talos)."""


def type_name(msg_type: type) -> str:
    """Return the ROS name of a message class: `geometry_msgs/msg/PoseArray`."""
    return f'{msg_type.__module__.split(".")[0]}/msg/{msg_type.__name__}'


def resolve(topic: str, namespace: str, node_name: str) -> str:
    """Resolve a node-relative topic as rclpy does: `~/x` in the node, `x` in its namespace."""
    namespace = namespace.rstrip('/')
    if topic.startswith('~/'):
        return f'{namespace}/{node_name}/{topic[2:]}'
    if topic.startswith('/'):
        return topic
    return f'{namespace}/{topic}'


class BagSink:
    """
    Writes every output of the pipeline into a bag, under the node's topic names.

    Messages are held and written about BATCH at a time, in the order they were sent: the pipeline
    and the writer then each run on warm caches instead of evicting each other's on every
    message. Each
    output's sender is the writer's `put`, given its connection and the current log time.
    """

    def __init__(self, writer, namespace: str = '', node_name: str = 'wbk'):
        """Write through `writer` (bag.writers: LocalWriter or ProcessWriter)."""
        self._writer = writer
        self._namespace, self._node_name = namespace, node_name
        self._connections: dict = {}
        self.write = writer.put
        """write(connection, log time, data): write a copy of `data` after what was sent before."""

    @property
    def log_ns(self) -> int:
        """Log time of the message being processed; outputs are written at it."""
        return self._writer.log_ns

    def flush(self) -> None:
        """Write every held message."""
        self._writer.flush()

    def connection(self, topic: str, msgtype: str, definition: str = '', qos: tuple = (),
                   type_hash: str = ''):
        """
        Return the writer's connection of a topic, added on first use.

        Its message definition comes from rosbags' typestore; a type it lacks (a robot's own
        messages, copied with --copy-all) takes the input's `definition`.
        """
        connection = self._connections.get(topic)
        if connection is None:
            connection = self._connections[topic] = self._writer.add_connection(
                topic, msgtype, definition, qos, type_hash)
        return connection

    def add(self, output: Output) -> Sender:
        """Return the sender writing `output` at the current log time."""
        connection = self.connection(resolve(output.topic, self._namespace, self._node_name),
                                     type_name(output.msg_type))
        writer = self._writer
        put = writer.put
        return lambda data: put(connection, writer.log_ns, data)

    def retire(self, output: Output) -> None:
        """Keep the connection: a bag's topics stay listed once written."""

    def at(self, log_ns: int) -> None:
        """Write the sends that follow at `log_ns`; write the held ones once BATCH are held."""
        writer = self._writer
        writer.log_ns = log_ns
        if writer.held >= BATCH:
            writer.flush()
