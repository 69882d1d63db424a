# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
From input bytes to output bytes, without rclpy nodes: shared by wbk_node and wbk_bag.

`config` holds the parameters as data, `processor` the input rules, `encoder` the output
messages, `outputs` the table of topics a `Sink` is opened with, `diagnostics` the report.
"""
