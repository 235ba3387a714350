"""The 15 muscles: parameters with the athlete changes, fitted geometry, signs, and forces."""
import casadi as ca
import numpy as np
import pytest
import yaml

from pitch_model.core.muscles import MuscleSet
from pitch_model.core.pitcher_data import default_data_file

pytestmark = pytest.mark.compute

MUSCLES = ["PT", "FCR", "FCU", "PL", "FDSL", "FDSR", "FDSM", "FDSI", "BIClong", "BICshort",
           "TRImed", "TRIlat", "TRIlong", "ANC", "BRA"]


@pytest.fixture(scope="module")
def muscles(pitcher):
    return MuscleSet.build(pitcher)


def arm_states(pitcher, muscles, n, seed, shrink=0.0):
    """Random configurations inside every muscle's fitted range, less ``shrink`` of it at each
    end (other coordinates at the initial pose)."""
    rng = np.random.default_rng(seed)
    q = np.tile(pitcher.initial_pose, (n, 1))
    lower = np.full(34, -np.inf)
    upper = np.full(34, np.inf)
    for g in muscles.geometry:
        lower[g.coordinates] = np.maximum(lower[g.coordinates], g.fit_lower)
        upper[g.coordinates] = np.minimum(upper[g.coordinates], g.fit_upper)
    used = np.isfinite(lower)
    lo, span = lower[used], upper[used] - lower[used]
    q[:, used] = lo + span * (shrink + (1 - 2 * shrink) * rng.random((n, used.sum())))
    return q


def test_all_15_muscles_with_cited_parameters_and_the_athlete_changes(pitcher, muscles):
    assert list(muscles.names) == MUSCLES
    with open(default_data_file().with_name("muscles.yaml"), encoding="utf-8") as stream:
        raw = yaml.safe_load(stream)
    for p in muscles.parameters:
        row = raw["muscles"][p.name]
        assert row["source"] in raw["references"]
        assert p.max_isometric_force == pytest.approx(1.3 * row["max_isometric_force"])
        assert p.optimal_fiber_length == pytest.approx(muscles.arm_scale * row["optimal_fiber_length"])
        assert p.tendon_slack_length == pytest.approx(muscles.arm_scale * row["tendon_slack_length"])
        assert p.activation_time_constant == 0.005
    # A taller pitcher has longer fibres and tendons, in proportion to the arm.
    other = MuscleSet.build(type(pitcher).build(height=2.0, body_mass=100.0))
    assert other.arm_scale / muscles.arm_scale == pytest.approx(2.0 / 1.905)


def test_moment_arms_are_minus_the_length_gradient(pitcher, muscles):
    q = arm_states(pitcher, muscles, 20, 1)
    r = muscles.moment_arms(q)
    h = 1e-6
    for j in set(np.concatenate([g.coordinates for g in muscles.geometry])):
        dq = np.zeros(34)
        dq[j] = h
        numeric = -(muscles.lengths(q + dq) - muscles.lengths(q - dq)) / (2 * h)
        assert np.abs(numeric - r[:, :, j]).max() < 1e-9
    # Sample by sample: CasADi's exact derivative of the symbolic lengths.
    x = ca.SX.sym("q", 34)
    jac = ca.Function("moment_arms", [x], [-ca.jacobian(muscles.symbolic_lengths(x), x)])
    for i in range(5):
        assert np.abs(np.array(jac(q[i])) - r[i]).max() < 1e-12


def _polynomial(data: dict, x: np.ndarray) -> np.ndarray:
    """sum_k c_k prod_j x_j ** e_kj of a muscle_geometry.yaml polynomial at ``x`` [n, vars]."""
    exponents, coefficients = np.asarray(data["exponents"]), np.asarray(data["coefficients"])
    return np.prod(x[:, None, :] ** exponents[None], axis=2) @ coefficients


def test_geometry_is_the_fitted_polynomials_scaled_to_the_pitcher(pitcher, muscles):
    q = arm_states(pitcher, muscles, 10, 2)
    with open(default_data_file().with_name("muscle_geometry.yaml"), encoding="utf-8") as stream:
        raw = yaml.safe_load(stream)["muscles"]
    L, pull, arms = muscles.lengths(q), muscles.pull_directions(q), muscles.entry_points(q)
    columns = {n: k for k, n in enumerate(pitcher.names)}
    for k, name in enumerate(muscles.names):
        row = raw[name]
        x = q[:, [columns[c] for c in row["coordinates"]]]
        np.testing.assert_allclose(L[:, k], muscles.arm_scale * _polynomial(row["length"], x), rtol=0, atol=1e-12)
        if row["line_of_action"] is None:
            assert not pull[:, k].any() and not arms[:, k].any()
            continue
        x = q[:, [columns[c] for c in row["line_of_action"]["coordinates"]]]
        d = _polynomial(row["line_of_action"], x)
        np.testing.assert_allclose(pull[:, k], d / np.linalg.norm(d, axis=1, keepdims=True), rtol=0, atol=1e-12)
        np.testing.assert_allclose(arms[:, k], muscles.arm_scale * _polynomial(row["entry_point"], x), rtol=0, atol=1e-12)


@pytest.mark.parametrize("group, coordinate, sign", [
    (["TRImed", "TRIlat", "TRIlong", "ANC"], "elbow_flexion_r", -1),   # triceps extend the elbow
    (["BRA"], "elbow_flexion_r", +1),                                  # brachialis flexes it
    (["BIClong", "BICshort"], "elbow_flexion_r", +1),
    (["PT"], "pro_sup_r", +1),                                         # pronator teres pronates
    (["FCU"], "wrist_flexion_r", +1),                                  # wrist flexors flex
    (["FCR"], "wrist_flexion_r", +1),
])
def test_muscle_actions_have_the_right_sign(pitcher, muscles, group, coordinate, sign):
    """Static check over the middle 70 % of each fitted range: activating only these muscles
    moves the joint torque (against the all-passive state, whose stretched antagonists pull too)
    the right way. At the range ends the reference geometry itself turns some of them (biceps
    near full extension, PT near full pronation, FCR at extreme wrist flexion)."""
    q = arm_states(pitcher, muscles, 200, 3, shrink=0.15)
    still = np.zeros_like(q)
    activation = np.zeros((200, 15))
    passive = muscles.generalized_forces(q, muscles.rigid_tendon_forces(activation, q, still))
    activation[:, muscles.index(group)] = 1.0
    active = muscles.generalized_forces(q, muscles.rigid_tendon_forces(activation, q, still))
    tau = (active - passive)[:, pitcher.names.index(coordinate)]
    assert np.all(sign * tau > 0), (group, coordinate, tau.min(), tau.max())


def test_extrapolation_warns_once_and_stays_finite(pitcher, caplog):
    muscles = MuscleSet.build(pitcher)
    q = np.tile(pitcher.initial_pose, (3, 1))
    q[:, pitcher.names.index("elbow_flexion_r")] = [2.5, 3.0, 3.1]  # beyond 130 deg
    with caplog.at_level("WARNING"):
        first = muscles.lengths(q)
        muscles.lengths(q)
    assert np.all(np.isfinite(first))
    assert sum("extrapolates" in r.message for r in caplog.records) == 1


def test_unknown_muscle_names_are_refused(muscles):
    with pytest.raises(KeyError, match="unknown muscle"):
        muscles.index(["BIClong", "deltoid"])
