"""The muscle-geometry reference (MyoSuite's MuJoCo arm) and the committed fit, out of process.

tools/fit_muscle_geometry.py runs in its own environment (mujoco, MyoSuite; never imported by the
project): PITCH_REFERENCE_PYTHON if set, else .venv-reference/bin/python at the repository root
(scripts/setup_env.sh creates it: python3.11 -m venv .venv-reference &&
.venv-reference/bin/pip install --no-deps -r tools/requirements-fit.txt).
  --check:  the coordinate map's signs, the reference's sanity checks and its continuity scan;
  --verify: the committed muscle_geometry.yaml against the reference on a fresh sample
            (length and every moment arm within 2 mm RMS, all 15 muscles).
"""
import os
import pathlib
import re
import subprocess

import pytest

pytestmark = pytest.mark.compute

REPO = pathlib.Path(__file__).resolve().parents[1]
TOOL = REPO / "tools" / "fit_muscle_geometry.py"
COORDINATES = ("shoulder_flexion_r", "shoulder_abduction_r", "shoulder_rotation_r", "elbow_flexion_r",
               "pro_sup_r", "wrist_deviation_r", "wrist_flexion_r")


def reference_python() -> pathlib.Path:
    """The reference environment's interpreter; a missing one fails the tests (no skip)."""
    configured = os.environ.get("PITCH_REFERENCE_PYTHON")
    python = pathlib.Path(configured) if configured else REPO / ".venv-reference" / "bin" / "python"
    if not (python.is_file() and os.access(python, os.X_OK)):
        source = "PITCH_REFERENCE_PYTHON" if configured else "the default location"
        pytest.fail(f"reference interpreter {python} ({source}) not found: create it with "
                    "`python3.11 -m venv .venv-reference && .venv-reference/bin/pip install --no-deps "
                    "-r tools/requirements-fit.txt` (scripts/setup_env.sh does), or set PITCH_REFERENCE_PYTHON",
                    pytrace=False)
    return python


_RUNS = {}


def run_tool(*args, timeout=300):
    """Run the tool once per argument list (in the test that first needs it: a missing
    interpreter then fails that test rather than erroring a fixture)."""
    if args not in _RUNS:
        # The project's environment (ROS set-up, .venv) must not leak into the reference's.
        env = {k: v for k, v in os.environ.items()
               if k not in ("PYTHONPATH", "PYTHONHOME", "PYTHONSTARTUP", "VIRTUAL_ENV")}
        _RUNS[args] = subprocess.run([str(reference_python()), str(TOOL), *args], cwd=REPO, env=env,
                                     capture_output=True, text=True, timeout=timeout)
    return _RUNS[args]


def test_check_passes():
    run = run_tool("--check")
    out = run.stdout + run.stderr
    assert run.returncode == 0, out
    assert not [ln for ln in out.splitlines() if "FAIL" in ln], out
    assert "JUMP" not in out, out
    assert re.search(r"^checks done in [\d.]+ s$", run.stdout, re.M), out


@pytest.mark.parametrize("coordinate", COORDINATES)
def test_check_confirms_each_coordinates_sign(coordinate):
    """Each of our coordinates, turned a few degrees in the reference, moves the arm its way."""
    run = run_tool("--check")
    lines = [ln.strip() for ln in run.stdout.splitlines()]
    assert any(re.match(rf"PASS {coordinate} \+\d+\b", ln) for ln in lines), run.stdout + run.stderr


def test_verify_all_15_muscles_within_2_mm():
    run = run_tool("--verify")
    out = run.stdout + run.stderr
    assert run.returncode == 0, out
    assert re.search(r"^VERIFY 15/15 passed$", run.stdout, re.M), out
