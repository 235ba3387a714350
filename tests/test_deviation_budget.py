"""Beyond the paper: the deviation budget (issue 29). Step 2 may move at most D deg RMS from the
reference in each body region; every solve reports how far it moved, per region."""
import math

import numpy as np
import pytest

from pitch_model.core.muscles import MuscleSet
from pitch_optimizer.core.cases import RequestError, load_cases, resolve
from pitch_optimizer.core.deviation import body_regions, deviation_rms, deviations, largest_deviation
from pitch_optimizer.core.pipeline import SolverCache, TrackingCache, solve_case
from pitch_optimizer.core.problem import declare

pytestmark = pytest.mark.compute

LIMITS = {"mesh_intervals": 5, "max_iterations": 3000, "max_wall_time": 300.0}   # a budget, not a count (test_support.py)
REGIONS = tuple(load_cases()["body_regions"])


def test_the_regions_cover_every_rotation_once_and_no_translation(pitcher):
    regions = body_regions()
    names = [n for coordinates in regions.values() for n in coordinates]
    assert sorted(names) == sorted(n for n in pitcher.names if n not in ("pelvis_tx", "pelvis_ty", "pelvis_tz"))
    assert set(regions) == {"legs_and_pelvis", "trunk", "throwing_arm", "glove_arm"}


def test_the_rms_distance_is_that_of_a_constant_offset_at_normalized_time(pitcher):
    reference_time = np.linspace(0.0, 0.7, 200)
    reference_q = np.tile(pitcher.initial_pose, (200, 1)) + np.sin(reference_time)[:, None]
    time = np.linspace(0.0, 0.5, 31)                     # another duration: compared at normalized time
    q = np.tile(pitcher.initial_pose, (31, 1)) + np.sin(time / 0.5 * 0.7)[:, None]
    arm = [pitcher.names.index(c) for c in body_regions()["throwing_arm"]]
    q[:, arm[0]] += math.radians(2.0)                    # one of the arm's 7 coordinates, 2 deg off
    moved = deviations(pitcher.names, time, q, reference_time, reference_q)
    assert moved["throwing_arm"] == pytest.approx(2.0 / math.sqrt(7), rel=1e-3)
    assert moved["trunk"] == pytest.approx(0.0, abs=1e-3) and moved["glove_arm"] == pytest.approx(0.0, abs=1e-3)
    assert deviation_rms(time, q, reference_time, reference_q, arm[1:]) == pytest.approx(0.0, abs=1e-3)
    name, largest = largest_deviation(pitcher.names, time, q, reference_time, reference_q)
    assert name == body_regions()["throwing_arm"][0] and largest == pytest.approx(2.0, rel=1e-3)


def test_one_number_sets_every_region_and_a_request_may_set_each(pitcher):
    spec = resolve(1, {"deviation_budget": 5.0, "deviation_budget_throwing_arm": 12.0}, LIMITS)
    assert spec.deviation_budgets == {"legs_and_pelvis": 5.0, "trunk": 5.0, "throwing_arm": 12.0, "glove_arm": 5.0}
    assert set(resolve(1, {}, LIMITS).deviation_budgets.values()) == {0.0}          # the paper: no budget
    for bad, shown in ((-2.0, "-2.0"), (float("nan"), "nan")):
        with pytest.raises(RequestError, match=rf"deviation_budget_trunk must .*{shown}"):
            resolve(1, {"deviation_budget_trunk": bad}, LIMITS)


def test_a_budget_adds_one_row_per_region_and_its_values_are_nlp_parameters(pitcher):
    from pitch_optimizer.core.pipeline import case_values
    from pitch_optimizer.core.reference import default_reference

    reference = default_reference(pitcher)

    def step_2(overrides):   # M_ref: the pipeline's, from step 1
        return declare("predictive", {**case_values(resolve(1, overrides, LIMITS), reference), "valgus_reference": 1.0})

    free, held, other = step_2({}), step_2({"deviation_budget": 5.0}), step_2({"deviation_budget": 9.0})
    assert [t.name for t in held.constraints if t.name == "deviation_budget"] == ["deviation_budget"] * len(REGIONS)
    assert not free.has("deviation_budget")
    assert held.key() == other.key() and held.key() != free.key()   # one built solver serves every budget
    assert dict(other.parameters)["deviation_budget_trunk"] == 9.0


@pytest.fixture(scope="module")
def free_and_budgeted(pitcher):
    """Case 1 on 5 intervals from one step 1: without a budget (measured: 18-31 deg RMS per region,
    it doubles the reference's ball speed), then within 15 deg in every region (10 deg was
    Infeasible_Problem_Detected here: docs/formulation.md, the deviation budget)."""
    muscles = MuscleSet.build(pitcher)
    cache, solvers = TrackingCache(), SolverCache()
    return [solve_case(pitcher, muscles, resolve(1, overrides, LIMITS), tolerance=1e-4, cache=cache, solvers=solvers)
            for overrides in ({}, {"deviation_budget": 15.0})]


@pytest.mark.solver
def test_within_a_budget_every_region_stays_within_it_at_the_cases_speed(free_and_budgeted):
    free, held = free_and_budgeted
    assert free.converged and held.converged, (free.status, held.status)
    assert max(free.deviations.values()) > 15.0                       # without it, the prediction moves farther
    assert all(d <= 15.0 * (1 + 1e-3) for d in held.deviations.values()), held.deviations
    # a region's mean square is its coordinates' mean: one coordinate is at least as far as its region
    assert held.largest_deviation[1] >= max(held.deviations.values()) * (1 - 1e-9)
    assert np.linalg.norm(held.solution["ball_vel"][-1]) == pytest.approx(41.6, abs=1e-3)

def test_the_main_jobs_budgets_become_one_request_each_with_the_regions_own():
    import argparse

    from pitch_optimizer.core.request_options import add_request_arguments, request_argv
    from pitch_optimizer.node.solve_client import request_of

    job, client = argparse.ArgumentParser(), argparse.ArgumentParser()
    add_request_arguments(job, several_cases=True)
    add_request_arguments(client)
    options = job.parse_args(["--case", "1", "3", "--budget", "2", "5", "--budget-glove-arm", "30"])
    requests = [request_of(client.parse_args(request_argv(options, case, budget))) for case in options.case for budget in options.budget]
    assert [(r.case_id, r.deviation_budget, r.deviation_budget_glove_arm) for r in requests] == [
        (1, 2.0, 30.0), (1, 5.0, 30.0), (3, 2.0, 30.0), (3, 5.0, 30.0)]
    spec = resolve(3, {k: getattr(requests[1], k) for k in ("deviation_budget", "deviation_budget_glove_arm")}, LIMITS)
    assert spec.deviation_budgets == {"legs_and_pelvis": 5.0, "trunk": 5.0, "throwing_arm": 5.0, "glove_arm": 30.0}
