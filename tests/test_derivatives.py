"""The NLP's structured derivatives (one mesh point's, assembled) against CasADi's derivatives of
the whole expanded NLP, and the on-disk cache of compiled functions."""
import os
import signal
import subprocess
import sys
import textwrap
import time

import casadi as ca
import numpy as np
import pytest

from pitch_model.core.muscles import MuscleSet
from pitch_optimizer.core.compiled import compiled, default_cache_directory
from pitch_optimizer.core.derivatives import NlpDerivatives, uncompiled
from pitch_optimizer.core.cases import resolve
from pitch_optimizer.core.pipeline import case_values
from pitch_optimizer.core.problem import declare
from pitch_optimizer.core.reference import default_reference
from pitch_optimizer.core.transcription import Transcription

pytestmark = pytest.mark.compute


def _reference_derivatives(tr, x, lam_f, lam_g):
    """f, grad f, g, dg/dx and the Hessian's upper triangle, by CasADi from the expanded NLP."""
    f, g = tr.nlp["f"], tr.nlp["g"]
    lagrangian = lam_f * f + ca.dot(ca.MX(lam_g), g)
    function = ca.Function("reference", [tr.x, tr.p], [f, ca.gradient(f, tr.x), g, ca.jacobian(g, tr.x),
                                                       ca.triu(ca.hessian(lagrangian, tr.x)[0])]).expand()
    return [np.array(ca.densify(v)) for v in function(x, tr.parameter_values)]


MESH = 3


def _problems(pitcher):
    """Case 3's steps (Eq. (3): the valgus term; effort weights 1 and 0.001)."""
    spec = resolve(3, {}, {"mesh_intervals": 5, "max_iterations": 10, "max_wall_time": 10.0})   # values only
    values = {**case_values(spec, default_reference(pitcher)), "valgus_reference": 30.0}
    return [declare("predictive", values), declare("tracking", values)]


@pytest.mark.parametrize("goal_index", [0, 1], ids=["predictive-eq3", "tracking"])
def test_structured_derivatives_equal_casadis_of_the_expanded_nlp(pitcher, goal_index):
    muscles = MuscleSet.build(pitcher)
    tr = Transcription(pitcher, muscles, _problems(pitcher)[goal_index], MESH)
    rng = np.random.default_rng(goal_index)
    x = tr.static_guess(0.7) + 0.1 * rng.standard_normal(tr.x.shape[0])
    lam_g = rng.standard_normal(tr.nlp["g"].shape[0])
    expected = _reference_derivatives(tr, x, 0.7, lam_g)
    for derivatives in (NlpDerivatives(tr, default_cache_directory()), NlpDerivatives(tr)):   # compiled, virtual machine
        f, grad = derivatives.grad_f(x, tr.parameter_values)
        g, jac = derivatives.jac_g(x, tr.parameter_values)
        hess = derivatives.hess_lag(x, tr.parameter_values, 0.7, lam_g)
        got = [np.array(ca.densify(v)) for v in (f, grad, g, jac, hess)]
        for name, want, have in zip(("f", "grad_f", "g", "jac_g", "hess_lag"), expected, got):
            assert have.shape == want.shape, name
            assert np.abs(have - want).max() <= 1e-12 * max(1.0, np.abs(want).max()), name
        lagrangian_gradient = np.array(derivatives.lagrangian_gradient(x, tr.parameter_values, lam_g)).ravel()
        assert np.allclose(lagrangian_gradient, expected[1].ravel() + expected[3].T @ lam_g, rtol=0, atol=1e-9)


def test_compiled_functions_are_cached_by_their_source(tmp_path):
    x, y = ca.SX.sym("x", 3), ca.SX.sym("y")
    first = ca.Function("first", [x, y], [ca.sin(x) * y])
    loaded, = compiled([first], tmp_path)
    libraries = sorted(tmp_path.glob("*.so"))
    assert len(libraries) == 1 and list(tmp_path.iterdir()) == libraries   # no partial files left
    assert np.allclose(np.array(loaded([0.1, 0.2, 0.3], 2.0)), np.array(first([0.1, 0.2, 0.3], 2.0)), rtol=0, atol=1e-15)
    stamp = libraries[0].stat().st_mtime_ns
    compiled([first], tmp_path)                                            # found, not compiled again
    assert sorted(tmp_path.glob("*.so")) == libraries and libraries[0].stat().st_mtime_ns == stamp
    changed = ca.Function("first", [x, y], [ca.cos(x) * y])              # same name, other source
    other, = compiled([changed], tmp_path)
    assert len(list(tmp_path.glob("*.so"))) == 2
    assert np.allclose(np.array(other([0.1, 0.2, 0.3], 2.0)).ravel(), 2.0 * np.cos([0.1, 0.2, 0.3]), rtol=0, atol=1e-15)


def test_a_killed_compilation_leaves_no_library_and_the_next_one_compiles(tmp_path):
    """SIGKILL during gcc: nothing under the library's name, so no later process loads a partial one."""
    script = textwrap.dedent(f"""
        import pathlib, casadi as ca
        from pitch_optimizer.core.compiled import compiled
        x = ca.SX.sym("x", 60)
        y = x
        for _ in range(40):
            y = ca.sin(ca.mtimes(ca.DM.ones(60, 60) / 60.0, y)) + x
        compiled([ca.Function("large", [x], [y])], pathlib.Path({str(tmp_path)!r}))   # gcc takes seconds
    """)
    job = subprocess.Popen([sys.executable, "-c", script], start_new_session=True)
    deadline = time.monotonic() + 60
    while not any(p.suffix == ".c" for p in tmp_path.rglob("*")) and time.monotonic() < deadline:
        time.sleep(0.02)   # until the source is written: gcc starts next
    time.sleep(0.5)
    assert job.poll() is None, "the compilation ended before it was killed"
    os.killpg(job.pid, signal.SIGKILL)   # python and its gcc
    job.wait()
    assert not list(tmp_path.glob("*.so"))
    x = ca.SX.sym("x", 2)
    small, = compiled([ca.Function("small", [x], [x * 2])], tmp_path)
    assert np.array(small([1.0, 2.0])).ravel().tolist() == [2.0, 4.0]
    assert [p.name for p in tmp_path.glob("*.so")] == [p.name for p in tmp_path.glob("small_*.so")]


def test_uncompiled_names_the_point_functions_a_directory_lacks(pitcher, tmp_path):
    muscles = MuscleSet.build(pitcher)
    problem = _problems(pitcher)[0]
    assert uncompiled(pitcher, muscles, tmp_path, problem.outputs) == ["point_y", "point_jac", "point_hess", "point_vjp"]
    NlpDerivatives(Transcription(pitcher, muscles, problem, MESH), default_cache_directory())   # compiles what it lacks
    assert uncompiled(pitcher, muscles, default_cache_directory(), problem.outputs) == []


def test_the_finite_difference_nlp_keeps_its_node_a_black_box(pitcher):
    """The benchmark's finite-difference problem (tests/benchmarks/solve_case.py) must differentiate
    the node numerically: its Jacobian is close to the exact one, but not equal to it."""
    muscles = MuscleSet.build(pitcher)
    problem = _problems(pitcher)[0]
    exact, numeric = (Transcription(pitcher, muscles, problem, MESH, fd) for fd in (False, True))
    x = exact.static_guess(0.7) + 0.05 * np.random.default_rng(3).standard_normal(exact.x.shape[0])
    jac = [np.array(ca.densify(ca.Function("j", [tr.x, tr.p], [ca.jacobian(tr.nlp["g"], tr.x)])(x, tr.parameter_values)))
           for tr in (exact, numeric)]
    difference = np.abs(jac[1] - jac[0]).max() / np.abs(jac[0]).max()
    assert 1e-12 < difference < 1e-4
