"""The front of a budget sweep (pitch_analysis.core.front) from run directories' summary.json:
the table and the figure, read back, every point that is no valid pitch marked."""
import json

import matplotlib.image
import pytest

from pitch_analysis.core.front import front_rows, front_table, write_front

pytestmark = pytest.mark.compute


def run(root, name, case_id, budget, ucl, varus, converged=True, is_motion=True, outside=()):
    """A run directory whose summary.json holds what the front reads (generated numbers)."""
    directory = root / name
    directory.mkdir()
    summary = {"request": {"case_id": case_id, "deviation_budget": budget},
               "case": {"deviation_budgets": {r: budget for r in ("legs_and_pelvis", "trunk", "throwing_arm", "glove_arm")}},
               "analysis": {"converged": converged, "is_motion": is_motion, "peak_ucl_load": ucl, "ball_speed_release": 41.6,
                            "measures": {"elbow_varus_moment": {"value": varus}},
                            "measures_in_band": {"in_band": 13 - len(outside), "total": 13, "not_in_band": list(outside)}}}
    (directory / "summary.json").write_text(json.dumps(summary))
    return directory


def test_the_front_lists_each_case_by_budget_and_marks_what_is_no_pitch(tmp_path):
    runs = [run(tmp_path, "c3-none", 3, 0.0, 20.0, 30.0), run(tmp_path, "c1-10", 1, 10.0, 60.0, 70.0, outside=["arm_slot"]),
            run(tmp_path, "c1-2", 1, 2.0, 90.0, 95.0, converged=False), run(tmp_path, "c1-none", 1, 0.0, 25.0, 8.0, is_motion=False,
                                                                              outside=["arm_slot", "stride_length"])]
    rows = front_rows(runs)
    assert [(r["case_id"], r["budget"]) for r in rows] == [(1, 2.0), (1, 10.0), (1, float("inf")), (3, float("inf"))]
    lines = front_table(rows).splitlines()[2:]
    assert lines[0].startswith("| 1 | 2 | NOT CONVERGED | 90.0 | 95.0 |")
    assert "| 1 | 10 | converged | 60.0 | 70.0 | 41.60 | 12 of 13 | arm_slot |" == lines[1]
    assert lines[2].startswith("| 1 | none | NO MOTION OF THE MODEL |") and lines[2].endswith("| 11 of 13 | arm_slot, stride_length |")
    table, figure = write_front(tmp_path / "study", runs)
    assert table.read_text().count("\n| ") == 2 + 4 and matplotlib.image.imread(figure).shape[2] in (3, 4)


def test_runs_without_a_budget_make_no_front(tmp_path):
    assert write_front(tmp_path / "study", [run(tmp_path, "a", 1, 0.0, 25.0, 8.0), run(tmp_path, "b", 2, 0.0, 35.0, 9.0)]) == []
    assert not (tmp_path / "study").exists()
