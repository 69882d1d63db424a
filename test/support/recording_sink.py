# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""A Sink that keeps every message sent: (topic, bytes, log time), in order."""


class RecordingSink:
    """Records what the pipeline sends, by output topic."""

    def __init__(self):
        self.sent = []
        self.retired = []
        self._log_ns = 0

    def add(self, output):
        return lambda payload: self.sent.append((output.topic, bytes(payload), self._log_ns))

    def retire(self, output):
        self.retired.append(output.topic)

    def at(self, log_ns):
        self._log_ns = log_ns

    def payloads(self, topic):
        """Every payload sent on `topic`, in order."""
        return [payload for sent_topic, payload, _ in self.sent if sent_topic == topic]
