"""A solution played forward (pitch_optimizer core.forward_play): the controls that a smooth
motion needs at its mesh points reproduce that motion, more closely on a finer mesh."""
import types

import numpy as np
import pytest

from conftest import smooth_arm_motion
from pitch_model.core.dynamics import forward_kinematics
from pitch_optimizer.core.forward_play import played_forward, played_release_speed
from pitch_optimizer.core.node_model import node_function

pytestmark = pytest.mark.compute


def test_the_controls_of_a_smooth_motion_play_it_back(pitcher, pitcher_muscles):
    node = node_function(pitcher, pitcher_muscles)
    free = pitcher.pitcher.reserve_coordinates
    errors = []
    for intervals in (20, 40):
        t, q, v, _, u, e, act, lam = smooth_arm_motion(pitcher, pitcher_muscles, node, intervals, amplitude=0.2)
        record = types.SimpleNamespace(time=t, q=q, v=v, actuator_controls=u, excitations=e, activations=act,
                                       contact_forces=lam[:, None, :])
        played, speed = played_forward(pitcher, node, record, free=free, steps=10)
        _, _, ball = forward_kinematics(pitcher, pitcher.create_data(), q, ["ball"], v)
        exact = np.linalg.norm(ball[:, 0], axis=1)
        errors.append((np.abs(played - q).max(), np.abs(speed - exact).max() / exact.max()))
    (coarse, _), (fine, fine_speed) = errors
    # Played open loop, the motion drifts away; less on the finer mesh (measured: 16.5 and 4.0 deg)
    assert fine < 0.5 * coarse and fine < np.radians(8.0) and fine_speed < 0.1, errors


def test_a_later_start_plays_the_rest(pitcher, pitcher_muscles):
    node = node_function(pitcher, pitcher_muscles)
    t, q, v, _, u, e, act, lam = smooth_arm_motion(pitcher, pitcher_muscles, node, 20, amplitude=0.2)
    record = types.SimpleNamespace(time=t, q=q, v=v, actuator_controls=u, excitations=e, activations=act,
                                   contact_forces=lam[:, None, :])
    played, speed = played_forward(pitcher, node, record, start=15, free=pitcher.pitcher.reserve_coordinates, steps=10)
    assert played.shape == (6, pitcher.nq) and speed.shape == (6,)
    np.testing.assert_allclose(played[0], q[15], atol=1e-12)
    assert np.abs(played - q[15:]).max() < np.radians(2.0)


def test_a_played_motion_that_diverges_is_no_motion(pitcher, pitcher_muscles):
    node = node_function(pitcher, pitcher_muscles)
    t, q, v, _, u, e, act, lam = smooth_arm_motion(pitcher, pitcher_muscles, node, 10, amplitude=0.2)
    solution = {"time": t, "q": q, "v": v, "u": 1e12 * u, "e": e, "act": act, "lam": lam}
    assert played_release_speed(pitcher, node, solution, free=pitcher.pitcher.reserve_coordinates) == float("inf")
    solution["u"] = u
    assert np.isfinite(played_release_speed(pitcher, node, solution, free=pitcher.pitcher.reserve_coordinates))
