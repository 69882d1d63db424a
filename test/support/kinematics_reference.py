# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Independent references for kinematics tests: random states and finite differences of FK."""

import numpy as np
import pinocchio as pin

EPS = 1e-6


def random_state(model, rng):
    """Draw a random configuration (base within 1 m) and velocity, in the model's q and v."""
    pin_model = model.pin_model
    lower, upper = pin_model.lowerPositionLimit, pin_model.upperPositionLimit
    lower = np.where(np.abs(lower) < 1e3, lower, -1.0)
    upper = np.where(np.abs(upper) < 1e3, upper, 1.0)
    pin.seed(int(rng.integers(1 << 31)))
    q = pin.randomConfiguration(pin_model, lower, upper)
    if model.coupling is not None:
        q = q[model.coupling.q_keep]
    return q, rng.standard_normal(model.nv)


def placement(model, q, frame):
    """World placement of a frame at q, by Pinocchio's forward kinematics."""
    data = model.pin_model.createData()
    pin.framesForwardKinematics(model.pin_model, data, model.full_configuration(q))
    return pin.SE3(data.oMf[model.frame_id(frame)])


def fd_twist(model, q, direction, frame):
    """
    Central finite difference of the frame's motion along a tangent direction of q.

    Returns the LOCAL twist and the world rotation and position for re-expressing it.
    """
    plus = placement(model, model.integrate(q, EPS * direction), frame)
    minus = placement(model, model.integrate(q, -EPS * direction), frame)
    here = placement(model, q, frame)
    local = (pin.log6(here.inverse() * plus).vector - pin.log6(here.inverse() * minus).vector)
    linear_world = (plus.translation - minus.translation) / (2 * EPS)
    return local / (2 * EPS), linear_world, here


def expected_twists(model, q, direction, frame):
    """Return the frame's twist along `direction` in each reference frame, by differences."""
    local, linear_world, here = fd_twist(model, q, direction, frame)
    angular_world = here.rotation @ local[3:]
    return {
        'LOCAL': local,
        'LOCAL_WORLD_ALIGNED': np.concatenate([linear_world, angular_world]),
        'WORLD': here.action @ local,
    }
