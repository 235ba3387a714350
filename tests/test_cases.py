"""Solve requests: the paper's cases, overrides, and refusals before any solve."""
import math

import pytest

from pitch_optimizer.core.cases import RequestError, resolve

pytestmark = pytest.mark.compute

DEFAULTS = {"mesh_intervals": 50, "max_iterations": 1000, "max_wall_time": 600.0}


def test_paper_cases():
    one, two, three = (resolve(k, {}, DEFAULTS) for k in (1, 2, 3))
    assert (one.target_ball_speed, two.target_ball_speed, three.target_ball_speed) == (41.6, 49.2, 33.5)
    assert one.w1_ball_speed == 15 and one.w2_foot_speed == 5 and one.w3_valgus == 0
    assert three.w3_valgus == 1 and one.c_shoulder_rotation == 1 and one.c_other == 0.001
    assert one.mesh_intervals == 50 and one.max_wall_time == 600.0


def test_overrides_and_custom_case():
    spec = resolve(0, {"target_ball_speed": 40.0, "w1_ball_speed": 20.0, "mesh_intervals": 12, "max_wall_time": 30.0}, DEFAULTS)
    assert spec.target_ball_speed == 40.0 and spec.w1_ball_speed == 20.0 and spec.w2_foot_speed == 5
    assert spec.mesh_intervals == 12 and spec.max_wall_time == 30.0
    assert resolve(3, {"target_ball_speed": 41.6}, DEFAULTS).w3_valgus == 1  # Case 3 at 93 mph
    assert spec.support_fraction == 0.0                                      # the paper's problem by default
    assert resolve(1, {"support_fraction": 0.2}, DEFAULTS).support_fraction == 0.2


@pytest.mark.parametrize("case_id, overrides, reason", [
    (4, {}, "case_id"),
    (0, {}, "needs target_ball_speed"),
    (1, {"target_ball_speed": math.nan}, "finite"),
    (1, {"target_ball_speed": -3.0}, "negative"),
    (1, {"w2_foot_speed": math.nan}, "finite"),
    (1, {"w1_ball_speed": -1.0}, "negative"),
    (1, {"mesh_intervals": 4}, "mesh_intervals"),
    (1, {"mesh_intervals": 1001}, "mesh_intervals"),
    (1, {"max_wall_time": -1.0}, "negative"),
    (1, {"max_wall_time": math.inf}, "finite"),
    (1, {"support_fraction": 1.5}, "at most 1"),
    (1, {"support_fraction": -0.2}, "negative"),
    (1, {"support_fraction": math.nan}, "finite"),
])
def test_bad_requests_are_refused_with_a_reason(case_id, overrides, reason):
    with pytest.raises(RequestError, match=reason):
        resolve(case_id, overrides, DEFAULTS)
