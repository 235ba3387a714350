"""The lead-foot contact law against OpenSim 4.6's own SmoothSphereHalfSpaceForce, its CasADi
form against its numpy form, and the same law on the mound's slope."""
import casadi
import numpy as np
import pytest

from oracles import ask_opensim
from pitch_model.core.contact import PARAMETERS, sphere_ground_force, sphere_mound_force

pytestmark = pytest.mark.compute


def opensim_forces(params, radius, states):
    """Sphere forces (world frame) from OpenSim, computed in a separate process (see oracles/)."""
    states = [[list(map(float, x)) for x in s] for s in states]
    return np.array(ask_opensim({"kind": "contact", "params": params, "radius": radius, "states": states}))


@pytest.mark.parametrize("radius", [0.03, 0.015])
def test_matches_opensim_smooth_sphere_half_space_force(pitcher, radius):
    params = {k: pitcher.pitcher.contact[k] for k in PARAMETERS}
    rng = np.random.default_rng(5)
    states = [(np.array([rng.normal() * 0.2, rng.normal() * 0.2, radius - rng.uniform(-0.005, 0.01)]),
               rng.normal(size=3) * 0.5, rng.normal(size=3) * 3.0) for _ in range(200)]
    expected = opensim_forces(params, radius, states)
    ours = np.array([sphere_ground_force(c, v, w, radius, params)[0] for c, v, w in states])
    assert np.abs(ours - expected).max() < 1e-9 * max(1.0, np.abs(expected).max())
    assert expected[:, 2].max() > 100.0  # the sample includes real contact, not only free flight


def test_casadi_form_equals_numpy_form(pitcher):
    params = pitcher.pitcher.contact
    c, v, w = casadi.SX.sym("c", 3), casadi.SX.sym("v", 3), casadi.SX.sym("w", 3)
    force, point = sphere_ground_force([c[i] for i in range(3)], [v[i] for i in range(3)], [w[i] for i in range(3)],
                                       0.03, params, ops=casadi)
    fn = casadi.Function("contact", [c, v, w], [casadi.vertcat(*force), casadi.vertcat(*point)])
    rng = np.random.default_rng(6)
    for _ in range(50):
        x = (np.array([0.1, -0.2, 0.03 - rng.uniform(0, 0.01)]), rng.normal(size=3), rng.normal(size=3))
        f_sym, p_sym = fn(*x)
        f_num, p_num = sphere_ground_force(*x, 0.03, params)
        assert np.abs(np.array(f_sym).ravel() - np.array(f_num)).max() < 1e-12 * max(1.0, np.abs(f_num).max())
        assert np.abs(np.array(p_sym).ravel() - np.array(p_num)).max() < 1e-15
    # Smooth enough for Newton steps: the Jacobian exists everywhere and is finite.
    jac = casadi.Function("contact_jacobian", [c, v, w], [casadi.jacobian(casadi.vertcat(*force), casadi.vertcat(c, v))])
    assert np.all(np.isfinite(np.array(jac([0, 0, 0.031], [0.1, 0, -0.2], [0, 0, 0]))))


def test_the_mound_is_the_flat_law_turned_onto_its_slope(pitcher):
    """A sphere pressed into the slope as deep as into flat ground, sliding along it, gets the flat
    ground's force turned by the slope's angle; one at flat-ground height over the slope is free."""
    params = pitcher.pitcher.contact
    theta = np.radians(params["mound_slope"])
    assert params["mound_slope"] == pytest.approx(np.degrees(np.arctan(1 / 12)), abs=0.01)   # 1 in per ft
    radius, depth, start = 0.03, 0.004, 0.4
    flat, flat_point = sphere_ground_force([0.0, 0.0, radius - depth], [0.3, 0.1, 0.0], [0.0, 0.0, 0.0], radius, params)
    down = np.array([np.cos(theta), 0.0, -np.sin(theta)])          # along the slope, toward +X
    normal = np.array([np.sin(theta), 0.0, np.cos(theta)])
    origin = np.array([start, 0.0, 0.0])                            # where the slope starts
    on_slope = origin + 1.0 * down + (radius - depth) * normal      # 1 m down the slope
    velocity = 0.3 * down + np.array([0.0, 0.1, 0.0])
    force, point = sphere_mound_force(on_slope, velocity, [0.0, 0.0, 0.0], radius, params, start)
    expected = flat[0] * down + np.array([0.0, flat[1], 0.0]) + flat[2] * normal
    assert np.array(force) == pytest.approx(expected, rel=1e-12)
    assert np.array(point) == pytest.approx(origin + 1.0 * down + flat_point[2] * normal, abs=1e-12)
    above = sphere_mound_force([start + 1.0, 0.0, radius - depth], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0], radius, params,
                               start)[0]
    assert abs(above[2]) < 1e-3 * flat[2]                           # 8 cm above the slope there
