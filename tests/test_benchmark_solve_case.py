"""The Case 1 benchmark runs through, both derivative modes and every ratio printed (on 5
intervals, the finite-difference run capped at half the exact one's time: its figures are
measured at 50, docs/benchmarks.md)."""
import pathlib
import subprocess
import sys

import pytest

pytestmark = pytest.mark.compute

BENCHMARK = pathlib.Path(__file__).parent / "benchmarks" / "solve_case.py"


def test_the_solve_case_benchmark_prints_both_runs_and_their_ratios():
    out = subprocess.run([sys.executable, str(BENCHMARK), "--mesh", "5", "--fd-cap", "0.5", "--tolerance", "1e-4"],
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    lines = out.stdout.splitlines()
    assert any(line.startswith("exact derivatives (CasADi AD)") and "Solve_Succeeded" in line for line in lines)
    assert any(line.startswith("finite differences, limited-memory") for line in lines)
    for ratio in ("set-up to step 2: cold", "wall-time ratio FD / AD:", "time-per-iteration ratio FD / AD:"):
        assert any(line.startswith(ratio) for line in lines), (ratio, out.stdout[-2000:])
