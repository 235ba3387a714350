"""The stride-geometry benchmark's two figures bracket the pelvis: every foot-plant pose that
inverse kinematics finds, from any start, lies at or below the bound; and the default reference,
its pelvis height held tighter, sinks less (docs/formulation.md, the well-posed formulation)."""
import pathlib
import sys

import numpy as np
import pytest

sys.path.insert(0, str(pathlib.Path(__file__).parent / "benchmarks"))
import stride_geometry  # noqa: E402
from levers import reference_with  # noqa: E402

pytestmark = pytest.mark.compute


@pytest.mark.parametrize("least", [None, 29.8])
def test_no_found_pose_is_above_the_bound(pitcher, least):
    geometry = stride_geometry.StrideGeometry(pitcher, least)
    rng = np.random.default_rng(7)
    for bh in (0.6, 0.8):
        stride = bh * float(pitcher.pitcher.height)
        bound = geometry.bound(stride)
        for _ in range(4):
            guess = np.clip(pitcher.initial_pose + rng.normal(0.0, 0.2, pitcher.nq), pitcher.lower, geometry.upper)
            q, residual = geometry.found(stride, guess)
            assert residual < 1e-4                          # m: the feet where they must be
            knee = np.degrees(q[geometry.knee])
            assert least is None or knee <= -least + 1e-9   # flexion is negative
            assert geometry.at(q, "pelvis")[2] <= bound + 1e-6
        assert 0.5 < bound < 1.0


def test_the_bound_falls_with_the_stride_and_the_knee(pitcher):
    free, flexed = stride_geometry.StrideGeometry(pitcher, None), stride_geometry.StrideGeometry(pitcher, 29.8)
    strides = [bh * float(pitcher.pitcher.height) for bh in (0.6, 0.7, 0.8)]
    assert np.all(np.diff([free.bound(s) for s in strides]) < 0)
    assert all(flexed.bound(s) < free.bound(s) for s in strides)


def test_a_tighter_pelvis_height_makes_a_reference_that_sinks_less(pitcher, tmp_path):
    data = pitcher.create_data()

    def drop(sd):
        data_file = tmp_path / str(sd) / "reference_pitch.yaml"
        reference = reference_with(pitcher, [f"solver.pelvis_height_sd={sd}"], data_file)
        assert data_file.is_file()
        z = [pitcher.frame_position(data, q, "pelvis")[2] for q in reference.q]
        return z[0] - min(z)

    assert drop(0.02) < drop(0.15)
    for path in ("solver.pelvis_height", "solvers.pelvis_height_sd"):
        with pytest.raises(SystemExit, match=f"no '{path}'"):
            reference_with(pitcher, [f"{path}=0.1"], tmp_path / "bad.yaml")
