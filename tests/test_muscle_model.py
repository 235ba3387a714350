"""De Groote-Fregly muscle curves against OpenSim 4.6's DeGrooteFregly2016Muscle, and the
dynamics built on them."""
import casadi as ca
import numpy as np
import pytest

from oracles import ask_opensim
from pitch_model.core import muscle_model as mm

pytestmark = pytest.mark.compute

PARAMS = mm.MuscleParameters(
    name="test", max_isometric_force=1000.0, optimal_fiber_length=0.1, tendon_slack_length=0.2,
    pennation_angle=0.2, max_contraction_velocity=10.0, activation_time_constant=0.005,
    deactivation_time_constant=0.04, tendon_strain_at_one_norm_force=0.049,
    passive_fiber_strain_at_one_norm_force=0.6,
)


@pytest.mark.parametrize("strain, passive_strain", [(0.049, 0.6), (0.033, 0.7)])
def test_curves_match_opensim(strain, passive_strain):
    p = mm.MuscleParameters(**{**PARAMS.__dict__, "tendon_strain_at_one_norm_force": strain,
                               "passive_fiber_strain_at_one_norm_force": passive_strain})
    points = {
        "active_force_length": np.linspace(0.2, 1.8, 161).tolist(),
        "passive_force_length": np.linspace(0.2, 1.8, 161).tolist(),
        "force_velocity": np.linspace(-1.0, 1.0, 201).tolist(),
        "tendon_force_length": np.linspace(0.98, 1.07, 91).tolist(),
    }
    expected = ask_opensim({"kind": "muscle_curves", "points": points, "params": {
        "tendon_strain_at_one_norm_force": strain, "passive_fiber_strain_at_one_norm_force": passive_strain}})
    ours = {
        "active_force_length": mm.active_force_length(np.array(points["active_force_length"])),
        "passive_force_length": mm.passive_force_length(np.array(points["passive_force_length"]), passive_strain),
        "force_velocity": mm.force_velocity(np.array(points["force_velocity"])),
        "tendon_force_length": mm.tendon_force_length(np.array(points["tendon_force_length"]), p.tendon_stiffness),
    }
    for curve in points:
        assert np.abs(ours[curve] - np.array(expected[curve])).max() < 1e-6, curve


def test_curve_landmarks():
    assert mm.active_force_length(1.0) == pytest.approx(1.0, abs=1e-3)
    assert mm.force_velocity(0.0) == pytest.approx(1.0, abs=1e-9)
    assert mm.force_velocity(-1.0) == pytest.approx(0.0, abs=1e-9)
    assert mm.force_velocity(1.0) == pytest.approx(1.794, abs=1e-3)  # eccentric multiplier at v_max
    assert mm.tendon_force_length(1.0 + PARAMS.tendon_strain_at_one_norm_force, PARAMS.tendon_stiffness) == pytest.approx(1.0)
    lt = np.linspace(1.0, 1.06, 7)
    assert np.allclose(mm.tendon_length_from_force(mm.tendon_force_length(lt, PARAMS.tendon_stiffness), PARAMS.tendon_stiffness), lt)


def test_activation_dynamics_rise_and_fall_with_their_time_constants():
    assert mm.activation_rate(0.0, 1.0, PARAMS) == pytest.approx(1.0 / (0.5 * PARAMS.activation_time_constant), rel=1e-6)
    assert mm.activation_rate(1.0, 0.0, PARAMS) == pytest.approx(-2.0 / PARAMS.deactivation_time_constant, rel=1e-6)
    a, dt = 0.0, 1e-5
    for _ in range(int(0.005 / dt)):  # one activation time constant of full excitation
        a += dt * mm.activation_rate(a, 1.0, PARAMS)
    assert 0.6 < a < 0.99


def test_compliant_tendon_equilibrium_agrees_with_rigid_tendon_when_tendon_is_stiff():
    """With a nearly inextensible tendon, the implicit equilibrium's consistent tendon force is
    the rigid-tendon force."""
    stiff = mm.MuscleParameters(**{**PARAMS.__dict__, "tendon_strain_at_one_norm_force": 1e-5})
    mt_length, activation = 0.3, 0.7
    rigid = mm.rigid_tendon_force(stiff, activation, mt_length, 0.0) / stiff.max_isometric_force
    ft = ca.SX.sym("ft")
    solve = ca.rootfinder("equilibrium", "newton", {"x": ft, "g": mm.equilibrium_residual(stiff, activation, mt_length, 0.0, ft, 0.0, ops=ca)})
    assert float(solve(x0=rigid)["x"]) == pytest.approx(rigid, rel=1e-3)


def test_symbolic_and_numeric_muscle_force_agree():
    a, lmt, vmt = ca.SX.sym("a"), ca.SX.sym("lmt"), ca.SX.sym("vmt")
    fn = ca.Function("rigid_force", [a, lmt, vmt], [mm.rigid_tendon_force(PARAMS, a, lmt, vmt, ops=ca)])
    rng = np.random.default_rng(3)
    for _ in range(100):
        x = (rng.random(), 0.27 + 0.06 * rng.random(), rng.normal() * 0.3)
        assert float(fn(*x)) == pytest.approx(mm.rigid_tendon_force(PARAMS, *x), rel=1e-12, abs=1e-12)
