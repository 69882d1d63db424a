# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""matplotlib for the reports, loaded on first use with a backend that needs no display."""

import functools


@functools.lru_cache(maxsize=None)
def pyplot():
    """Return matplotlib.pyplot on the Agg backend (imported once: about a third of a second)."""
    import matplotlib
    matplotlib.use('Agg')
    from matplotlib import pyplot as loaded
    return loaded
