"""Benchmark: geometry and force of the 15 muscles for 1000 samples.

Run: `source scripts/setup_env.sh && python tests/benchmarks/muscle_forces.py`. Side by side in
one run: the numpy path of MuscleSet, the same expressions as one CasADi SX function mapped over
the samples (virtual machine), and that function compiled to C with gcc (target < 1 ms), serial
and OpenMP-parallel over the 2 cores. The compiled rows start from CasADi matrices; converting
numpy arrays to them in CasADi's Python bindings is timed separately.
Outputs per sample: 15 lengths, 15 x 34 moment arms (sparse), 15 rigid-tendon forces.
"""
import os
import subprocess
import sys
import tempfile

import casadi as ca
import numpy as np

from pitch_model.core import muscle_model as mm
from pitch_model.core.model import PitcherModel
from pitch_model.core.muscles import MuscleSet

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from timing import timed  # noqa: E402

N, REPEATS = 1000, 20



def sample_function(muscles: MuscleSet) -> ca.Function:
    q, v, a = ca.SX.sym("q", 34), ca.SX.sym("v", 34), ca.SX.sym("a", 15)
    L = muscles.symbolic_lengths(q)
    R = -ca.jacobian(L, q)
    dL = -R @ v
    F = ca.vertcat(*[mm.rigid_tendon_force(p, a[k], L[k], dL[k], ops=ca) for k, p in enumerate(muscles.parameters)])
    return ca.Function("muscles", [q, v, a], [L, R, F])


def compiled(fn: ca.Function, directory: str, flags=("-O2",)) -> ca.Function:
    source = fn.generate(f"{fn.name()}.c", {"with_header": False})
    library = os.path.join(directory, f"{fn.name()}.so")
    subprocess.run(["gcc", *flags, "-fPIC", "-shared", source, "-o", library], check=True, cwd=os.getcwd())
    os.remove(source)
    return ca.external(fn.name(), library)


def main():
    model = PitcherModel.build()
    muscles = MuscleSet.build(model)
    rng = np.random.default_rng(0)
    q = np.tile(model.initial_pose, (N, 1))
    for g in muscles.geometry:
        q[:, g.coordinates] = g.fit_lower + (g.fit_upper - g.fit_lower) * rng.random((N, len(g.coordinates)))
    v = rng.normal(size=(N, 34))
    act = rng.random((N, 15))

    def numpy_path():
        muscles.lengths(q), muscles.moment_arms(q), muscles.rigid_tendon_forces(act, q, v)

    one = sample_function(muscles)
    batch = one.map(N)
    Q, V, A = ca.DM(q.T), ca.DM(v.T), ca.DM(act.T)
    with tempfile.TemporaryDirectory() as tmp:
        os.chdir(tmp)
        fast = compiled(batch, tmp)
        parallel = compiled(one.map(N, "openmp"), tmp, ("-O2", "-fopenmp"))
        rows = [
            ("numpy (MuscleSet)", timed(numpy_path, REPEATS)[0]),
            ("CasADi SX, mapped, virtual machine", timed(lambda: batch(Q, V, A), REPEATS)[0]),
            ("CasADi SX, mapped, compiled (gcc -O2)", timed(lambda: fast(Q, V, A), REPEATS)[0]),
            ("  the same, OpenMP on 2 cores", timed(lambda: parallel(Q, V, A), REPEATS)[0]),
            ("  the same from numpy (conversions)", timed(lambda: fast(q.T, v.T, act.T), REPEATS)[0]),
        ]
        L_c, _, F_c = fast(q.T, v.T, act.T)
        assert np.allclose(np.array(L_c).T, muscles.lengths(q), atol=1e-12)
        assert np.allclose(np.array(F_c).T, muscles.rigid_tendon_forces(act, q, v), atol=1e-8)
    print(f"15 muscles x {N} samples (lengths, moment arms, rigid-tendon forces), median of {REPEATS}")
    base = rows[0][1]
    for name, ms in rows:
        print(f"  {name:<40} {ms:8.3f} ms   x{base / ms:7.1f} vs numpy")


if __name__ == "__main__":
    sys.exit(main())
