"""The OCP-solver benchmark runs through on 3 stages: both solvers timed and the ratio printed
(its figures are measured at 50 stages, README "Benchmarks")."""
import pathlib
import subprocess
import sys

import pytest

pytestmark = pytest.mark.compute

BENCHMARK = pathlib.Path(__file__).parent / "benchmarks" / "ocp_solvers.py"


def test_the_ocp_solver_benchmark_times_ipopt_and_fatrop():
    out = subprocess.run([sys.executable, str(BENCHMARK), "--stages", "3", "--iterations", "3"],
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    lines = [line.split() for line in out.stdout.splitlines()]
    for solver in ("ipopt", "fatrop"):
        assert any(words[:1] == [solver + ":"] and "ms/iteration" in words for words in lines), (solver, out.stdout[-2000:])
    ratio = [words for words in lines if words[:5] == ["time", "per", "iteration", "fatrop", "/"]]
    assert len(ratio) == 1 and float(ratio[0][-1]) > 0.0, out.stdout[-2000:]
