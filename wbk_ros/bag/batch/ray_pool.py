# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
A batch as Ray tasks: one per bag, on a Ray cluster or a local Ray instance.

Each task runs the bag into OUTDIR, which every worker must see (a shared file system), and
returns only its summary row: no bag travels through Ray's object store. Workers need wbk_ros
and its dependencies installed, as on the machine that starts the batch.
"""

import logging
import os
from typing import Iterator

from wbk_ros.bag.batch.tasks import run_bag

INSTALL = ('--ray needs Ray: pip install -r requirements-ray.txt (in a ROS install: '
           'pip install "ray>=2.9")')


class RayMissing(Exception):
    """Ray is not installed; the text says how to install it."""


def run_on_ray(tasks: list, address: str, cpus: int) -> Iterator[tuple]:
    """
    Yield (task, row) as each bag's task finishes.

    `address` '': a local Ray instance of `cpus` CPUs, on loopback, without dashboard.
    """
    os.environ.setdefault('RAY_USAGE_STATS_ENABLED', '0')
    try:
        import ray
    except ImportError:
        raise RayMissing(INSTALL) from None
    settings = {'address': address} if address else {
        'num_cpus': cpus, 'include_dashboard': False, '_node_ip_address': '127.0.0.1'}
    ray.init(**settings, logging_level=logging.ERROR, log_to_driver=False)
    try:
        remote = ray.remote(num_cpus=1)(run_bag)
        pending = {remote.remote(task): task for task in tasks}
        while pending:
            ready, _ = ray.wait(list(pending), num_returns=1)
            task = pending.pop(ready[0])
            yield task, ray.get(ready[0])
    finally:
        ray.shutdown()
