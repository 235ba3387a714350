"""The analysis core (Eq. (2), throw progress, Table 2, reserves, GRF) on a synthetic trajectory,
against direct computations with the pitcher model (the real-pitch measures: test_pitch_measures.py)."""
import dataclasses
import json

import numpy as np
import pytest

from pitch_analysis.core.analysis import NO_MOTION, ElbowSeries, analyse, in_process_elbow
from pitch_analysis.core.pitch_measures import MEASURE_FRAMES, MEASURE_NAMES
from pitch_analysis.core.settings import AnalysisSettings
from pitch_model.core.trajectory import Trajectory, TrajectoryError
from pitch_model.core.elbow import articulation_moment_arm, elbow_loads
from pitch_model.core.muscles import MuscleSet
from pitch_samples import synthetic_analysis, synthetic_trajectory

pytestmark = pytest.mark.compute


@pytest.fixture(scope="module")
def muscles(pitcher):
    return MuscleSet.build(pitcher)


@pytest.fixture(scope="module")
def sample(pitcher, muscles):
    return synthetic_analysis(pitcher, muscles)


def peaks(pitcher):
    return dict(zip(pitcher.names, pitcher.peak_torques))


def test_eq2_from_the_shoulder_rotation_control_and_the_model_compression(pitcher, muscles, sample):
    tr, an = sample
    k = pitcher.names.index("shoulder_rotation_r")
    np.testing.assert_allclose(an.shoulder_rotation_torque, tr.actuator_controls[:, k] * 450.0)
    loads = elbow_loads(pitcher, muscles, pitcher.create_data(), tr.q, tr.v, tr.a, tr.muscle_forces)
    np.testing.assert_allclose(an.joint_compression, loads.joint_compression)
    assert an.d_art == pytest.approx(0.0186)  # the default 1.905 m pitcher
    np.testing.assert_allclose(an.articulation_moment, loads.joint_compression * articulation_moment_arm(pitcher))
    np.testing.assert_allclose(an.ucl_moment, an.shoulder_rotation_torque - an.articulation_moment)
    assert np.all(an.ucl_load >= 0) and np.all(an.ucl_load[an.ucl_moment < 0] == 0)
    np.testing.assert_array_equal(an.ucl_load[an.ucl_moment > 0], an.ucl_moment[an.ucl_moment > 0])
    k = int(np.argmax(an.ucl_moment))
    assert an.peak_ucl_load == an.ucl_moment[k] and an.peak_ucl_progress == an.throw_progress[k]


def test_throw_progress_runs_from_motion_start_to_release(sample):
    tr, an = sample
    assert an.throw_progress[0] == 0.0 and an.throw_progress[-1] == pytest.approx(100.0)
    np.testing.assert_allclose(np.diff(an.throw_progress), 100 * np.diff(tr.time) / tr.time[-1])


def test_table_2_peak_activation_during_arm_acceleration(sample):
    tr, an = sample
    mer = int(np.argmin(tr.q[:, tr.coordinate_names.index("shoulder_rotation_r")]))
    assert an.arm_acceleration_start == an.throw_progress[mer] and 70 < an.arm_acceleration_start < 80
    for j, name in enumerate(tr.muscle_names):
        k = mer + int(np.argmax(tr.activations[mer:, j]))
        assert an.peak_activation[j] == tr.activations[k, j]
        assert an.peak_activation_progress[j] == an.throw_progress[k]
    rows = an.summary()["table_2"]
    assert [r["muscle"] for r in rows] == list(tr.muscle_names)


def test_reserves_in_percent_of_the_peak_joint_torque_with_excursions(pitcher, sample):
    tr, an = sample
    for j, name in enumerate(an.reserve_coordinates):
        k = pitcher.names.index(name)
        np.testing.assert_allclose(an.reserve_percent[:, j], 100 * tr.actuator_controls[:, k])
    flagged = {e.coordinate for e in an.reserve_excursions}
    limit = AnalysisSettings.load().reserve_excursion_percent
    assert flagged == {c for j, c in enumerate(an.reserve_coordinates) if np.max(np.abs(an.reserve_percent[:, j])) > limit}
    assert 0 < len(flagged) < len(an.reserve_coordinates)  # the synthetic controls reach 2 to 30 %


def test_ground_reactions_in_body_weight_and_lead_foot_air_time(pitcher, sample):
    tr, an = sample
    weight = pitcher.body_weight          # the model's BW: body mass x gravity, the ball excluded
    np.testing.assert_allclose(an.grf_percent_bw, 100 * tr.contact_forces / weight)
    # The synthetic lead foot lands at 80 % of the motion: in the air about 80 % of the time.
    assert an.lead_foot_air_share == pytest.approx(80.0, abs=100.0 / tr.n_samples + 1)
    assert 80.0 <= an.lead_foot_contact_progress <= 84.0


def test_a_record_without_ground_or_muscle_forces_says_so_instead_of_reporting_zeros(pitcher, muscles, sample):
    # A measured pitch's record: its contact and muscle forces (and activations) are zero.
    tr, an = sample
    assert tr.has_ground_forces and tr.has_muscle_forces and an.lacks == ()
    standing = dataclasses.replace(tr, contact_forces=np.zeros_like(tr.contact_forces))
    bare = dataclasses.replace(standing, muscle_forces=np.zeros_like(tr.muscle_forces), activations=np.zeros_like(tr.activations))
    no_ground, no_forces = (analyse(r, in_process_elbow(pitcher, muscles), peaks(pitcher), pitcher.pitcher.reserve_coordinates)
                            for r in (standing, bare))
    assert np.isnan(no_ground.lead_foot_air_share) and np.isnan(no_ground.lead_foot_contact_progress)
    np.testing.assert_array_equal(no_ground.peak_activation, an.peak_activation)   # the muscles are still there
    assert no_ground.headline().endswith("; no ground forces in this record")
    assert np.all(np.isnan(no_forces.peak_activation)) and np.all(np.isnan(no_forces.peak_activation_progress))
    assert no_forces.lacks == ("no ground forces in this record", "no muscle forces in this record")
    summary = no_forces.summary()
    assert summary["has_ground_forces"] is False and summary["has_muscle_forces"] is False
    assert summary["lead_foot_air_share"] is None and summary["lead_foot_contact_progress"] is None
    assert [r["muscle"] for r in summary["table_2"]] == list(tr.muscle_names)
    assert all(r["peak_activation"] is None and r["progress_at_peak"] is None for r in summary["table_2"])
    json.dumps(summary, allow_nan=False)                                           # strict JSON: NaN as null
    assert no_forces.arm_acceleration_start == an.arm_acceleration_start          # the kinematics still give it


def test_a_solution_its_own_controls_do_not_reproduce_is_marked(pitcher, muscles, sample):
    tr, an = sample
    assert an.is_motion is True and NO_MOTION not in an.headline()
    release = an.ball_speed_release
    for played, verdict in ((0.5 * release, False), (float("nan"), None),
                            ((1 + 0.99 * an.motion_check_share) * release, True)):
        other = analyse(dataclasses.replace(tr, played_ball_speed=played), in_process_elbow(pitcher, muscles),
                        peaks(pitcher), pitcher.pitcher.reserve_coordinates)
        assert other.is_motion is verdict
        assert (NO_MOTION in other.headline()) is (verdict is False)
        summary = other.summary()
        assert summary["is_motion"] is verdict and (summary["played_ball_speed"] is None) is (verdict is None)
        json.dumps(summary, allow_nan=False)


def test_shoulder_external_rotation_range(sample):
    tr, an = sample
    rotation = np.degrees(tr.q[:, tr.coordinate_names.index("shoulder_rotation_r")])
    assert an.shoulder_external_rotation_range == pytest.approx(rotation.max() - rotation.min())


def _flat(tr: Trajectory, **changes):
    fields = {f.name: getattr(tr, f.name) for f in dataclasses.fields(tr)}
    fields.update(changes)
    return fields


@pytest.mark.parametrize("change, reason", [
    (lambda tr: {"q": tr.q[:, :-1]}, "q has"),
    (lambda tr: {"muscle_forces": np.where(np.arange(tr.muscle_forces.size).reshape(tr.muscle_forces.shape) == 3, np.nan, tr.muscle_forces)}, "muscle_forces contains NaN"),
    (lambda tr: {"time": tr.time[::-1]}, "strictly increasing"),
    (lambda tr: {"time": tr.time[:1], "q": tr.q[:1]}, "at least 2 samples"),
])
def test_bad_trajectories_are_refused_with_the_reason(pitcher, muscles, change, reason):
    tr = synthetic_trajectory(pitcher, muscles)
    with pytest.raises(TrajectoryError, match=reason):
        Trajectory.from_flat(**_flat(tr, **change(tr)))


def test_a_trajectory_of_another_model_is_refused(pitcher, muscles):
    tr = synthetic_trajectory(pitcher, muscles)
    other = Trajectory.from_flat(**_flat(tr, coordinate_names=tuple(reversed(tr.coordinate_names))))
    with pytest.raises(TrajectoryError, match="coordinates"):
        analyse(other, in_process_elbow(pitcher, muscles), peaks(pitcher), pitcher.pitcher.reserve_coordinates)


def test_elbow_series_fields_are_what_the_model_gives(pitcher, muscles, sample):
    tr, _ = sample
    series = in_process_elbow(pitcher, muscles)(tr)
    assert isinstance(series, ElbowSeries) and series.body_weight == pitcher.body_weight
    assert series.joint_compression.shape == series.shoulder_rotation_moment.shape == (tr.n_samples,)
    assert series.elbow_reaction.shape == (tr.n_samples, 6)
    assert set(series.frame_positions) == set(series.frame_velocities) == set(MEASURE_FRAMES)


def test_the_analysis_carries_every_measure_and_its_verdict(sample):
    _, an = sample
    assert list(an.measures) == list(an.verdicts) == list(MEASURE_NAMES)
    summary = an.summary()
    assert list(summary["measures"]) == list(MEASURE_NAMES)
    assert summary["measures_in_band"]["total"] == 13
    for name, entry in summary["measures"].items():
        assert entry["value"] == pytest.approx(an.measures[name].value) and entry["unit"] == an.measures[name].unit
        assert entry["in_band"] == an.verdicts[name].in_band and entry["sources_in_band"] == list(an.verdicts[name].sources_in_band)
