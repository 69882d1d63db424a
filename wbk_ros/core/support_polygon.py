# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The support polygon of the stance contacts, and the centre of mass's margin to its edge."""

import math
from typing import Sequence

import numpy as np


def support_polygon(points: np.ndarray) -> np.ndarray:
    """
    Return the convex hull of (n, 2) points, counter-clockwise, without repeats (Andrew's chain).

    Fewer than three distinct points, or points on one line, give the points themselves (one)
    or the segment's two ends.
    """
    unique = sorted({(float(x), float(y)) for x, y in points})
    if len(unique) <= 2:
        return np.array(unique).reshape(-1, 2)
    lower: list = []
    upper: list = []
    for chain, ordered in ((lower, unique), (upper, reversed(unique))):
        for point in ordered:
            while len(chain) >= 2 and _cross(chain[-2], chain[-1], point) <= 0.0:
                chain.pop()
            chain.append(point)
    hull = lower[:-1] + upper[:-1]
    if len(hull) < 3:
        return np.array([unique[0], unique[-1]])
    return np.array(hull)


def signed_distance(point: Sequence[float], polygon: np.ndarray) -> float:
    """
    Distance [m] from a 2-D point to the polygon's edge: positive inside, negative outside.

    A polygon of one point or a segment has no inside: the distance to it, negated.
    """
    x, y = float(point[0]), float(point[1])
    corners = [tuple(map(float, corner)) for corner in polygon]
    if len(corners) == 1:
        return -math.hypot(x - corners[0][0], y - corners[0][1])
    edges = list(zip(corners, corners[1:] + corners[:1])) if len(corners) > 2 else [
        (corners[0], corners[1])]
    nearest = min(_to_segment(x, y, a, b) for a, b in edges)
    inside = len(corners) > 2 and all(_cross(a, b, (x, y)) >= 0.0 for a, b in edges)
    return nearest if inside else -nearest


def _cross(o: tuple, a: tuple, b: tuple) -> float:
    """Return the z of (a - o) x (b - o): positive when o, a, b turn counter-clockwise."""
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def _to_segment(x: float, y: float, a: tuple, b: tuple) -> float:
    dx, dy = b[0] - a[0], b[1] - a[1]
    length = dx * dx + dy * dy
    t = 0.0 if length == 0.0 else min(max(((x - a[0]) * dx + (y - a[1]) * dy) / length, 0.0), 1.0)
    return math.hypot(x - a[0] - t * dx, y - a[1] - t * dy)
