# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The node's Sink: one rclpy publisher per output, sent to as raw CDR bytes."""

from rclpy.node import Node

from wbk_ros.node.qos import LATCHED_QOS, OUTPUT_QOS
from wbk_ros.pipeline.encode.outputs import Output, Sender


class PublisherSink:
    """Creates a publisher for each output opened, kept until the output is retired."""

    def __init__(self, node: Node):
        self._node = node
        self._publishers: dict = {}

    def add(self, output: Output) -> Sender:
        """
        Return the function that publishes CDR bytes on the output's publisher.

        `Publisher.publish(bytes)` type-checks and takes the handle's use guard on every call,
        half of its cost. The guard keeps a publisher from being destroyed while it publishes;
        here every publish and every destroy runs in the node's one mutually exclusive callback
        group, so they never overlap. It takes a bytearray (copied as it is published), so a
        message's own buffer is sent without a copy into `bytes` first.
        """
        publisher = self._publishers.get(output)
        if publisher is None:
            publisher = self._publishers[output] = self._node.create_publisher(
                output.msg_type, output.topic, LATCHED_QOS if output.latched else OUTPUT_QOS)
        return publisher.handle.publish_raw

    def retire(self, output: Output) -> None:
        """Destroy the output's publisher."""
        publisher = self._publishers.pop(output, None)
        if publisher is not None:
            self._node.destroy_publisher(publisher)

    def at(self, log_ns: int) -> None:
        """Publish now: a live node has no log time to set."""
