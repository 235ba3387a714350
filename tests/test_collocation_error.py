"""The collocation error (pitch_optimizer core.collocation_error): zero where a motion satisfies
the dynamics, second order in the mesh step for a smooth motion."""
import numpy as np
import pytest

from pitch_model.core.actuators import Actuators
from conftest import smooth_arm_motion
from pitch_optimizer.core.collocation_error import CollocationError, midpoint_residuals
from pitch_optimizer.core.node_model import node_function

pytestmark = pytest.mark.compute

@pytest.fixture(scope="module")
def node(pitcher, pitcher_muscles):
    return node_function(pitcher, pitcher_muscles)


def test_a_motion_that_satisfies_the_dynamics_at_its_points_has_a_second_order_error(pitcher, pitcher_muscles, node):
    peaks = []
    for intervals in (10, 20, 40):
        t, q, v, a, u, e, act, lam = smooth_arm_motion(pitcher, pitcher_muscles, node, intervals)
        at_points = np.array(node.map(len(t))(q=q.T, v=v.T, a=a.T, u=u.T, e=e.T, act=act.T, lam=lam.T)["dyn"])
        assert np.abs(at_points).max() < 1e-9
        residuals = midpoint_residuals(node, t, q, v, a, u, e, act, lam)
        assert residuals.shape == (intervals, pitcher.nq)
        peaks.append(np.abs(residuals).max())
    assert peaks[0] > 1e-3, "the midpoints lie between the points, where the motion is interpolated"
    for coarse, fine in zip(peaks, peaks[1:]):
        assert 3.0 < coarse / fine < 5.5, peaks


def test_a_motion_held_still_has_no_error(pitcher, pitcher_muscles, node):
    t, q, v, a, u, e, act, lam = smooth_arm_motion(pitcher, pitcher_muscles, node, 10)
    still = [np.repeat(x[:1], len(t), axis=0) for x in (q, v, a, u, e, act, lam)]
    still[1][:] = 0.0
    still[2][:] = 0.0
    still[3] = np.array(node.map(len(t))(q=still[0].T, v=still[1].T, a=still[2].T, u=np.zeros_like(q).T,
                                         e=e.T, act=act.T, lam=lam.T)["dyn"]).T * pitcher.peak_torques / Actuators.of(pitcher).peak_torques
    assert np.abs(midpoint_residuals(node, t, *still)).max() < 1e-9


def test_the_summary_names_the_worst_interval_and_the_release_interval():
    residuals = np.zeros((5, 3))
    residuals[1, 2], residuals[4, 0] = -2.0, 0.5
    error = CollocationError.of(residuals, ("a", "b", "c"))
    assert (error.peak, error.interval, error.coordinate, error.release_interval) == (2.0, 1, "c", 0.5)
