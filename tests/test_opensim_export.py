"""The exported OpenSim model (.osim) against ours, with OpenSim 4.6 in its own process
(tests/oracles): it loads without warnings, and its mass, kinematics, inverse dynamics and
muscle paths are ours."""
import json
import subprocess
import sys

import numpy as np
import pinocchio as pin
import pytest

from oracles import ask_opensim
from pitch_model.core.model import PitcherModel
from pitch_model.core.muscles import MuscleSet
from pitch_model.core.opensim_export import OpenSimError, describe, export, opensim_exponents, to_ground

pytestmark = pytest.mark.compute

POINTS = ("ball", "hand_r", "hand_l", "foot_r", "foot_l", "rear_foot", "lead_heel", "lead_toe", "elbow_r", "head_vertex")


@pytest.fixture(scope="module")
def pitcher():
    model = PitcherModel.build(1.83, 88.0)      # not the data file's pitcher: scaling is exported too
    return model, MuscleSet.build(model)


@pytest.fixture(scope="module")
def states(pitcher):
    """Random poses within the bounds (the muscles' within their fitted ranges), speeds, accelerations."""
    model, muscles = pitcher
    rng = np.random.default_rng(7)
    lower, upper = model.lower.copy(), model.upper.copy()
    for g in muscles.geometry:
        lower[g.coordinates] = np.maximum(lower[g.coordinates], g.fit_lower)
        upper[g.coordinates] = np.minimum(upper[g.coordinates], g.fit_upper)
    q = rng.uniform(lower, upper, size=(6, model.nq))
    return q, rng.normal(0.0, 3.0, q.shape), rng.normal(0.0, 20.0, q.shape), rng.uniform(0.0, 1.0, (6, len(muscles.names)))


@pytest.fixture(scope="module")
def opensim(pitcher, states, tmp_path_factory):
    model, muscles = pitcher
    path = export(tmp_path_factory.mktemp("osim") / "pitcher.osim", model, muscles)
    q, v, a, activations = states
    points = {name: [model.pitcher.landmarks[name][0], list(model.pitcher.landmarks[name][1])]
              if name in model.pitcher.landmarks else [name, [0.0, 0.0, 0.0]] for name in POINTS}
    return path, ask_opensim({"kind": "model", "osim": str(path), "coordinates": list(model.names), "q": q.tolist(),
                              "u": v.tolist(), "udot": a.tolist(), "points": points, "muscles": list(muscles.names),
                              "activations": activations.tolist()})


def test_the_model_loads_in_opensim_without_warnings(opensim):
    path, answer = opensim
    assert path.stat().st_size > 0
    assert "warn" not in answer["log"].lower() and "error" not in answer["log"].lower(), answer["log"]
    # The rear-foot point constraint holds at the default pose (our initial pose).
    assert answer["default_constraint_error"] < 1e-12


def test_mass_and_centre_of_mass_are_ours(pitcher, states, opensim):
    model, _ = pitcher
    data = model.pin_model.createData()
    assert opensim[1]["mass"] == pytest.approx(model.total_mass, rel=1e-12)
    for q, com in zip(states[0], opensim[1]["com"]):
        ours = pin.centerOfMass(model.pin_model, data, model.to_pin(q))
        np.testing.assert_allclose(com, to_ground(ours), atol=1e-9)


def test_ball_hands_and_feet_are_where_ours_are_to_a_nanometre(pitcher, states, opensim):
    model, _ = pitcher
    data = model.create_data()
    for q, points in zip(states[0], opensim[1]["points"]):
        ours = [to_ground(model.frame_position(data, q, name)) for name in POINTS]
        np.testing.assert_allclose(points, ours, atol=1e-9, rtol=0)


def test_inverse_dynamics_is_ours_to_a_micronewton_metre(pitcher, states, opensim):
    model, _ = pitcher
    data = model.pin_model.createData()
    for q, v, a, tau in zip(*states[:3], opensim[1]["inverse_dynamics"]):
        ours = model.from_pin(pin.rnea(model.pin_model, data, model.to_pin(q), model.to_pin(v), model.to_pin(a)))
        np.testing.assert_allclose(tau, ours, atol=1e-6, rtol=0)


def test_muscle_lengths_and_moment_arms_are_our_polynomials(pitcher, states, opensim):
    model, muscles = pitcher
    q = states[0]
    lengths, arms = np.array(opensim[1]["lengths"]), np.array(opensim[1]["moment_arms"])
    length_error = np.abs(lengths - muscles.lengths(q)).max(axis=0)
    arm_error = np.abs(arms - muscles.moment_arms(q)).max(axis=(0, 2))
    print("muscle: max |length error| (m), max |moment-arm error| (m)")
    for name, dl, dr in zip(muscles.names, length_error, arm_error):
        print(f"  {name:<9} {dl:.1e} {dr:.1e}")
    assert length_error.max() < 1e-9 and arm_error.max() < 1e-9


def test_rigid_tendon_forces_are_ours(pitcher, states, opensim):
    """DeGrooteFregly2016Muscle with ignore_tendon_compliance at random activations, speeds included."""
    model, muscles = pitcher
    q, v, _, activations = states
    ours = muscles.rigid_tendon_forces(activations, q, v)
    np.testing.assert_allclose(opensim[1]["tendon_forces"], ours, rtol=1e-9, atol=1e-9)
    assert np.all(ours > 0.0)


def test_opensims_coefficient_order_is_the_nested_one():
    assert opensim_exponents(3, 2) == [(0, 0, 0), (0, 0, 1), (0, 0, 2), (0, 1, 0), (0, 1, 1), (0, 2, 0),
                                       (1, 0, 0), (1, 0, 1), (1, 1, 0), (2, 0, 0)]


def test_an_existing_file_is_kept_without_overwrite_and_opensims_own_message_is_reported(pitcher, opensim, tmp_path):
    model, muscles = pitcher
    path, _ = opensim
    before = path.read_bytes()
    with pytest.raises(FileExistsError, match="overwrite"):
        export(path, model)
    assert path.read_bytes() == before
    out = subprocess.run([sys.executable, "-m", "pitch_model.core.opensim_export", str(path)], capture_output=True, text=True)
    assert out.returncode == 2 and "--overwrite" in out.stderr
    bad = describe(model, muscles)
    bad["joints"][1]["parent"] = "no_such_body"
    out = subprocess.run([sys.executable, "-m", "pitch_model.opensim_side.build", str(tmp_path / "bad.osim")],
                         input=json.dumps(bad), capture_output=True, text=True)
    assert out.returncode == 1 and out.stderr.startswith("OpenSim: ") and not (tmp_path / "bad.osim").exists()
    assert issubclass(OpenSimError, RuntimeError)
