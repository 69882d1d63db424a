# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Joint velocities differentiated from positions: closed forms, the circle, the noise formula."""

import math

import numpy as np
from support.robots import DEMO_URDF
from wbk_ros.core import RobotModel, RobotState
from wbk_ros.estimation.joint_velocity import differenced_variance, JointVelocityFilter


def demo_model() -> RobotModel:
    return RobotModel.from_file(DEMO_URDF)


def feed(model, positions_of, rate=500.0, seconds=1.0, cutoff=30.0, names=None):
    """Run the filter over positions_of(t) (joint order); return (times, velocities)."""
    state = RobotState(model)
    names = names or model.joint_names
    differ = JointVelocityFilter(model, cutoff)
    out = []
    for k in range(int(seconds * rate)):
        t = k / rate
        update = state.set_joints(names, positions_of(t))
        differ.update(state.q, state.v, state.slots_of(names), int(round(t * 1e9)))
        out.append([state.v[model.joint_slots[n].idx_v] for n in names])
        assert update.unknown == ()
    return np.array(out)


def test_a_ramp_settles_on_its_rate_and_the_head_turns_on_the_circle():
    model = demo_model()
    rates = np.linspace(-2.0, 2.0, len(model.joint_names))
    head = model.joint_names.index('head_yaw')

    def positions(t):
        values = rates * t
        values[head] = math.remainder(3.0 * t, 2 * math.pi)
        return values

    velocities = feed(model, positions, seconds=2.0)
    expected = rates.copy()
    expected[head] = 3.0
    assert np.allclose(velocities[-1], expected, atol=1e-9)


def test_a_sine_below_the_cutoff_has_the_low_pass_gain_and_lag():
    model = demo_model()
    frequency, cutoff, rate = 2.0, 30.0, 500.0

    def positions(t):
        return np.full(len(model.joint_names), 0.5 * math.sin(2 * math.pi * frequency * t))

    velocities = feed(model, positions, rate=rate, seconds=3.0, cutoff=cutoff)[:, 0]
    omega = 2 * math.pi * frequency
    response = 1.0 / complex(1.0, frequency / cutoff)
    times = np.arange(len(velocities)) / rate
    expected = 0.5 * omega * abs(response) * np.cos(omega * (times - 0.5 / rate)
                                                    + np.angle(response))
    assert np.max(np.abs(velocities[-500:] - expected[-500:])) < 0.02 * 0.5 * omega


def test_white_position_noise_gives_the_variance_the_formula_says():
    model = demo_model()
    rng = np.random.default_rng(0)
    noise, rate, cutoff = 1e-3, 400.0, 25.0
    velocities = feed(model, lambda t: rng.normal(scale=noise, size=len(model.joint_names)),
                      rate=rate, seconds=10.0, cutoff=cutoff)[100:]
    expected = differenced_variance(noise, cutoff, 1.0 / rate)
    assert abs(velocities.var() / expected - 1.0) < 0.05


def test_joints_of_another_publisher_keep_their_own_stamps():
    model = demo_model()
    legs = [n for n in model.joint_names if 'hip' in n or 'knee' in n or 'ankle' in n]
    state = RobotState(model)
    differ = JointVelocityFilter(model, 1e6)
    slots = state.slots_of(legs)
    for k in range(5):
        state.set_joints(legs, np.full(len(legs), 0.01 * k))
        settled = differ.update(state.q, state.v, slots, k * 10_000_000)
    assert settled
    assert np.allclose([state.v[model.joint_slots[n].idx_v] for n in legs], 1.0)
    others = [n for n in model.joint_names if n not in legs]
    assert not differ.update(state.q, state.v, state.slots_of(others), 50_000_000)


def test_one_position_gives_no_velocity_whether_the_slots_are_a_slice_or_indices():
    model = demo_model()
    for names in (model.joint_names, model.joint_names[::-1]):
        state = RobotState(model)
        differ = JointVelocityFilter(model, 30.0)
        slots = state.set_joints(names, np.zeros(len(names))).slots
        assert not differ.update(state.q, state.v, slots, 0)
        assert differ.variance(1e-3) == math.inf
        state.set_joints(names, np.full(len(names), 0.01))
        assert differ.update(state.q, state.v, slots, 10_000_000)
