"""The real-pitch measures on constructed motions whose answers are known (the net elbow and
shoulder moments against a Newton-Euler sum by hand, angular velocities against Pinocchio's, the
angles and lengths on placed landmarks), the band verdicts on constructed values, and the run's
outputs that carry them (summary, report, figure, UclLoad)."""
import dataclasses
import json

import matplotlib.image
import numpy as np
import pinocchio as pin
import pytest

from pitch_analysis.core.analysis import analyse, in_process_elbow
from pitch_analysis.core.figures import measures_figure, plot_measures
from pitch_analysis.core.pitch_measures import MEASURE_NAMES, Measure, measures, segment_angular_velocity
from pitch_analysis.core.published_ranges import (
    IN_BAND, KEY_MEASURES, NO_SOURCE, NOT_COMPUTED, OUTSIDE, PublishedRanges, SourceRow, band_count, band_verdicts)
from pitch_analysis.core.report import report_text
from pitch_analysis.core.settings import AnalysisSettings
from pitch_analysis.core.ucl_load import ucl_load_fields
from pitch_analysis.core.units import BodyScale
from pitch_model.core.elbow import VALGUS_RESISTING_AXIS
from pitch_model.core.muscles import MuscleSet
from pitch_samples import synthetic_trajectory

pytestmark = pytest.mark.compute


@pytest.fixture(scope="module")
def muscles(pitcher):
    return MuscleSet.build(pitcher)


@pytest.fixture(scope="module")
def base(pitcher, muscles):
    """A synthetic pitch (in-range motion, lead foot landing at 80 %) and its model series."""
    tr = synthetic_trajectory(pitcher, muscles, n=30)
    return tr, in_process_elbow(pitcher, muscles)(tr)


def motion(tr, q, v, a=None):
    """``tr`` with these coordinates (a zero unless given)."""
    return dataclasses.replace(tr, q=q, v=v, a=np.zeros_like(q) if a is None else a)


def scale(pitcher):
    return BodyScale(pitcher.pitcher.height, pitcher.pitcher.body_mass, pitcher.pitcher.gravity)


# --- the net moments, against Newton-Euler by hand -------------------------------------------
def subtree_wrench(pitcher, q, v, a, joint):
    """World wrench (force, moment about the joint centre) the parent applies to ``joint``'s
    subtree: the sum over its bodies of d(momentum)/dt minus gravity, from Pinocchio's body
    velocities and accelerations (forwardKinematics), not from its rnea."""
    pm, pd = pitcher.pin_model, pitcher.pin_model.createData()
    pin.forwardKinematics(pm, pd, pitcher.to_pin(q), pitcher.to_pin(v), pitcher.to_pin(a))
    jid = pitcher.joints[joint]
    centre = pd.oMi[jid].translation
    force, moment = np.zeros(3), np.zeros(3)
    gravity = pin.Motion(np.array([0.0, 0.0, -pitcher.pitcher.gravity, 0.0, 0.0, 0.0]))
    for j in pm.subtrees[jid]:
        inertia, body_v = pm.inertias[j], pd.v[j]
        f = inertia * (pd.a[j] - pd.oMi[j].actInv(gravity)) + body_v.cross(inertia * body_v)   # body frame
        world = pd.oMi[j].act(f)                                                               # about the world origin
        force += world.linear
        moment += world.angular - np.cross(centre, world.linear)
    return force, moment, pd


def test_net_elbow_varus_and_shoulder_moments_equal_a_newton_euler_sum(pitcher, muscles):
    rng = np.random.default_rng(3)
    q = np.clip(pitcher.initial_pose + rng.normal(0, 0.3, (3, pitcher.nq)), pitcher.lower, pitcher.upper)
    v, a = rng.normal(0, 5.0, (3, pitcher.nq)), rng.normal(0, 50.0, (3, pitcher.nq))
    tr = dataclasses.replace(synthetic_trajectory(pitcher, muscles, n=3), q=q, v=v, a=a)
    series = in_process_elbow(pitcher, muscles)(tr)
    pm = pitcher.pin_model
    shoulder = pitcher.joints["shoulder_r"]          # the joint of shoulder_rotation_r, its last coordinate
    column = pm.joints[shoulder].idx_v
    varus, internal = [], []
    for k in range(3):
        _, moment, pd = subtree_wrench(pitcher, q[k], v[k], a[k], "elbow_r")
        R = pin.updateFramePlacement(pm, pd, pitcher.frame_ids["humerus_r"]).rotation
        np.testing.assert_allclose(series.elbow_reaction[k, 3:], R.T @ moment, rtol=1e-9, atol=1e-8)
        varus.append(VALGUS_RESISTING_AXIS @ R.T @ moment)
        _, moment, pd = subtree_wrench(pitcher, q[k], v[k], a[k], "shoulder_r")
        pin.computeJointJacobians(pm, pd, pitcher.to_pin(q[k]))
        axis = pin.getJointJacobian(pm, pd, shoulder, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)[3:, column]
        internal.append(axis @ moment)               # a revolute joint's generalized force: its axis . the moment
    np.testing.assert_allclose(series.shoulder_rotation_moment, internal, rtol=1e-9, atol=1e-8)
    m = measures(tr, series)
    assert m["elbow_varus_moment"].value == pytest.approx(max(varus), rel=1e-9)
    assert m["shoulder_internal_rotation_moment"].value == pytest.approx(max(internal), rel=1e-9)
    bw_h = pitcher.body_weight * pitcher.pitcher.height
    for name in ("elbow_varus_moment", "shoulder_internal_rotation_moment"):
        assert m[name].unit == "N m"
        assert m[name].also["%BW x BH"] == pytest.approx(100 * m[name].value / bw_h, rel=1e-12)


def test_a_static_forearm_carries_the_moment_of_its_weight(pitcher, muscles):
    """At rest the net elbow moment balances gravity on the forearm, hand and ball:
    M = -sum (c_i - o) x m_i g, by hand from the bodies' centres of mass."""
    rng = np.random.default_rng(5)
    q = np.clip(pitcher.initial_pose + rng.normal(0, 0.4, (4, pitcher.nq)), pitcher.lower, pitcher.upper)
    tr = motion(synthetic_trajectory(pitcher, muscles, n=4), q, np.zeros_like(q))
    series = in_process_elbow(pitcher, muscles)(tr)
    pm, pd = pitcher.pin_model, pitcher.pin_model.createData()
    g = np.array([0.0, 0.0, -pitcher.pitcher.gravity])
    elbow = pitcher.joints["elbow_r"]
    for k in range(4):
        pin.forwardKinematics(pm, pd, pitcher.to_pin(q[k]))
        centre = pd.oMi[elbow].translation
        moment = -sum(np.cross(pd.oMi[j].act(pm.inertias[j].lever) - centre, pm.inertias[j].mass * g) for j in pm.subtrees[elbow])
        R = pin.updateFramePlacement(pm, pd, pitcher.frame_ids["humerus_r"]).rotation
        np.testing.assert_allclose(series.elbow_reaction[k, 3:], R.T @ moment, rtol=1e-9, atol=1e-9)


# --- kinematic measures ----------------------------------------------------------------------
def upright(pitcher, n):
    q = np.zeros((n, pitcher.nq))
    q[:, pitcher.names.index("pelvis_ty")] = 1.0
    return q


def test_a_pelvis_spinning_about_the_vertical_at_a_known_rate(pitcher, muscles, base):
    tr, _ = base
    n, rate = tr.n_samples, 12.0                    # rad/s about world +Z (pelvis_rotation, upright)
    q, v = upright(pitcher, n), np.zeros((n, pitcher.nq))
    k = pitcher.names.index("pelvis_rotation")
    q[:, k] = np.linspace(-1.0, 1.0, n)
    v[:, k] = rate * np.sin(np.linspace(0.1, 3.0, n))
    spun = motion(tr, q, v)
    m = measures(spun, in_process_elbow(pitcher, muscles)(spun))
    peak = np.degrees(v[:, k].max())
    assert m["max_pelvis_rotational_velo"].value == pytest.approx(peak, rel=1e-9)
    assert m["max_torso_rotational_velo"].value == pytest.approx(peak, rel=1e-9)   # lumbar at rest: one body


def test_segment_angular_velocities_equal_pinocchio_s(pitcher, muscles, base):
    tr, _ = base
    rng = np.random.default_rng(11)
    n = tr.n_samples
    q = np.clip(pitcher.initial_pose + rng.normal(0, 0.3, (n, pitcher.nq)), pitcher.lower, pitcher.upper)
    v = rng.normal(0, 3.0, (n, pitcher.nq))
    moving = motion(tr, q, v)
    m = measures(moving, in_process_elbow(pitcher, muscles)(moving))
    pm, pd = pitcher.pin_model, pitcher.pin_model.createData()
    expected = {"pelvis": [], "torso": []}
    for k in range(n):
        pin.forwardKinematics(pm, pd, pitcher.to_pin(q[k]), pitcher.to_pin(v[k]))
        for frame in expected:
            w = pin.getFrameVelocity(pm, pd, pitcher.frame_ids[frame], pin.ReferenceFrame.LOCAL_WORLD_ALIGNED).angular
            expected[frame].append(np.degrees(w[2]))
    assert m["max_pelvis_rotational_velo"].value == pytest.approx(max(expected["pelvis"]), rel=1e-9)
    assert m["max_torso_rotational_velo"].value == pytest.approx(max(expected["torso"]), rel=1e-9)


def test_segment_angular_velocity_of_points_on_a_rigid_body():
    rng = np.random.default_rng(2)
    omega, points = rng.normal(size=(5, 3)), rng.normal(size=(5, 4, 3))
    velocities = rng.normal(size=(5, 1, 3)) + np.cross(omega[:, None], points)
    np.testing.assert_allclose(segment_angular_velocity(points, velocities), omega, rtol=1e-12, atol=1e-12)


def test_joint_rates_and_maximum_external_rotation(pitcher, base):
    tr, series = base
    col = pitcher.names.index
    q, v = tr.q.copy(), np.zeros_like(tr.v)
    q[:, col("shoulder_rotation_r")] = np.radians(np.linspace(10.0, -165.0, tr.n_samples))
    v[:, col("shoulder_rotation_r")] = np.radians(np.linspace(-500.0, 7000.0, tr.n_samples))
    v[:, col("elbow_flexion_r")] = np.radians(np.linspace(300.0, -2500.0, tr.n_samples))
    m = measures(motion(tr, q, v), series)
    assert m["max_shoulder_external_rotation"].value == pytest.approx(165.0)
    assert m["max_shoulder_internal_rotational_velo"].value == pytest.approx(7000.0)
    assert m["max_elbow_extension_velo"].value == pytest.approx(2500.0)


def placed(series, **positions):
    """``series`` with these landmarks at fixed world positions."""
    n = series.joint_compression.size
    frames = {**series.frame_positions, **{name: np.tile(p, (n, 1)) for name, p in positions.items()}}
    return dataclasses.replace(series, frame_positions=frames)


@pytest.mark.parametrize("slot", [0.0, 30.0, 59.4, 90.0, 120.0])
def test_arm_slot_is_the_forearm_s_angle_above_horizontal_seen_from_home_plate(base, slot):
    tr, series = base
    s = np.radians(slot)   # forearm toward the throwing side (-Y) and up (+Z); its X component does not count
    m = measures(tr, placed(series, elbow_r=np.array([0.1, -0.4, 1.6]),
                            wrist_r=np.array([0.1, -0.4, 1.6]) + 0.27 * np.array([0.5, -np.cos(s), np.sin(s)])))
    assert m["arm_slot"].value == pytest.approx(slot, abs=1e-9)


def test_torso_tilts_of_the_mid_hip_to_mid_shoulder_line(base):
    tr, series = base
    lateral, anterior = np.radians(25.0), np.radians(-10.0)     # toward the glove side (+Y); backward (-X)
    top = np.array([np.tan(anterior), np.tan(lateral), 1.0]) * 0.5 + np.array([0.3, 0.0, 1.0])
    m = measures(tr, placed(series, hip_r=np.array([0.3, -0.1, 1.0]), hip_l=np.array([0.3, 0.1, 1.0]),
                            shoulder_r=top + [0.05, -0.2, 0.0], shoulder_l=top - [0.05, -0.2, 0.0]))
    assert m["torso_lateral_tilt_br"].value == pytest.approx(25.0)
    assert m["torso_anterior_tilt_br"].value == pytest.approx(-10.0)


def test_stride_lead_force_and_knee_extension_from_foot_plant(pitcher, base):
    tr, series = base
    n, weight = tr.n_samples, pitcher.body_weight
    forces = np.zeros((n, 3, 3))
    forces[20:, 0, 2] = np.linspace(0.1, 1.5, n - 20) * weight        # heel: over 2 % BW from sample 20 on
    forces[19, 0, 2] = 0.019 * weight                                # just below the threshold
    forces[25:, 1, 2] = 0.5 * weight                                 # toe: peak of both 2.0 BW at the end
    q = tr.q.copy()
    q[:, pitcher.names.index("knee_angle_l")] = np.radians(np.where(np.arange(n) < 20, -80.0, -45.0))
    q[-1, pitcher.names.index("knee_angle_l")] = np.radians(-37.0)
    landed = dataclasses.replace(tr, q=q, contact_forces=forces)
    ankles = placed(series, ankle_r=np.array([-0.2, 0.0, 0.1]), ankle_l=np.array([1.4, 0.3, 0.1]))
    m = measures(landed, ankles)
    height = pitcher.pitcher.height
    assert m["stride_length"].value == pytest.approx(1.6 / height) and m["stride_length"].unit == "BH"
    assert m["stride_length"].also["m"] == pytest.approx(1.6)
    assert "foot plant at t = " + f"{tr.time[20] - tr.time[0]:.3f}" in m["stride_length"].note
    assert m["lead_grf_z_max"].value == pytest.approx(2.0) and m["lead_grf_z_max"].also["N"] == pytest.approx(2.0 * weight)
    assert m["lead_knee_extension_from_fp_to_br"].value == pytest.approx(8.0)


def test_without_ground_forces_the_measures_say_what_they_cannot_give(pitcher, base):
    """A measured pitch's record: no ground forces. Foot plant then comes from the kinematics (a
    lead contact sphere at the ground); the lead force is NaN with the reason."""
    tr, series = base
    settings = AnalysisSettings.load()
    n = tr.n_samples
    radius = settings.lead_sphere_radii["lead_toe"]
    toe = np.tile([1.3, 0.3, 0.2], (n, 1))
    toe[12:, 2] = radius + 0.5 * settings.foot_plant_contact_height   # on the ground from sample 12
    frames = {**series.frame_positions, "lead_toe": toe, "lead_heel": np.tile([1.2, 0.3, 0.3], (n, 1))}
    bare = dataclasses.replace(tr, contact_forces=np.zeros_like(tr.contact_forces))
    m = measures(bare, dataclasses.replace(series, frame_positions=frames), settings)
    assert np.isnan(m["lead_grf_z_max"].value) and "no ground forces" in m["lead_grf_z_max"].note
    ankle = series.frame_positions["ankle_l"][12, 0] - series.frame_positions["ankle_r"][12, 0]
    assert m["stride_length"].also["m"] == pytest.approx(ankle)
    assert "lead contact sphere" in m["stride_length"].note
    airborne = measures(bare, series, settings)        # the synthetic pose never reaches the ground
    assert np.isnan(airborne["stride_length"].value) and np.isnan(airborne["lead_knee_extension_from_fp_to_br"].value)
    assert "no foot plant" in airborne["stride_length"].note
    assert all(np.isfinite(airborne[name].value) for name in MEASURE_NAMES
               if name not in ("stride_length", "lead_grf_z_max", "lead_knee_extension_from_fp_to_br"))


# --- band verdicts ---------------------------------------------------------------------------
def row(value, sd=None, unit="deg", level="COL", where="T", label="Src", value_high=None, minus=None, context=""):
    return SourceRow(label.lower(), label, f"{label} et al.", value, value_high, minus, sd, unit, level, 10, where, "x", context)


def ranges_of(rows: dict) -> PublishedRanges:
    return PublishedRanges(("PRO", "COL"), 2.0, 0.25, {name: tuple(r) for name, r in rows.items()})


def measure(name, value, unit="deg"):
    return Measure(name, value, unit, {})


def test_band_verdicts_on_constructed_values(pitcher):
    rows = {
        "a": [row(50.0, 5.0, label="A")],                                     # band 40-60
        "b": [row(50.0, 5.0, label="B")],
        "c": [row(100.0, label="C")],                                         # no SD: 75-125
        "d": [row(50.0, 5.0, level="AM", label="D"), row(50.0, 5.0, where="S", label="E"),
              row(50.0, 5.0, context="plane not named", label="F")],          # context only
        "e": [row(4.7, unit="%BW x BH", level="PRO", value_high=5.1, label="G")],   # range, converted to N m
        "f": [row(19.2, 1.7, unit="N/kg", label="H")],                        # N/kg -> BW (/ g)
        "g": [row(46.8, minus=38.0, label="I")],                              # derived: 8.8, 6.6-11.0
        "h": [row(50.0, 5.0, label="J")],
    }
    s = scale(pitcher)
    bw_h = pitcher.body_weight * pitcher.pitcher.height / 100.0
    values = {"a": measure("a", 59.9), "b": measure("b", 60.1), "c": measure("c", 124.0), "d": measure("d", 50.0),
              "e": measure("e", 6.3 * bw_h, "N m"), "f": measure("f", 19.2 / 9.80665 + 0.34, "BW"),
              "g": measure("g", 10.9), "h": measure("h", float("nan"))}
    v = band_verdicts(values, ranges_of(rows), s)
    assert v["a"].status == IN_BAND and v["a"].sources_in_band == ("A",) and v["a"].in_band
    assert v["b"].status == OUTSIDE and not v["b"].in_band and v["b"].bands[0].high == pytest.approx(60.0)
    assert v["c"].status == IN_BAND and (v["c"].bands[0].low, v["c"].bands[0].high) == pytest.approx((75.0, 125.0))
    assert v["d"].status == NO_SOURCE and not v["d"].in_band
    assert all(b.contains and not b.counted for b in v["d"].bands)      # shown, not counted
    assert [b.context for b in v["d"].bands] == ["level AM", "secondary source", "plane not named"]
    assert v["e"].status == IN_BAND
    assert (v["e"].bands[0].low, v["e"].bands[0].high) == pytest.approx((4.7 * 0.75 * bw_h, 5.1 * 1.25 * bw_h))
    assert v["f"].status == IN_BAND and v["f"].bands[0].high == pytest.approx((19.2 + 3.4) / 9.80665)
    assert v["g"].status == IN_BAND and (v["g"].bands[0].low, v["g"].bands[0].high) == pytest.approx((6.6, 11.0))
    assert v["h"].status == NOT_COMPUTED and not v["h"].in_band
    count = band_count(v)
    assert count.in_band == 5 and count.total == 8 and set(count.not_in_band) == {"b", "d", "h"}
    assert not count.key_measures_in_band


def test_the_key_measures_count(pitcher):
    rows = {name: [row(10.0, 1.0)] for name in MEASURE_NAMES}
    values = {name: measure(name, 10.0) for name in MEASURE_NAMES}
    values["stride_length"] = measure("stride_length", 99.0)
    count = band_count(band_verdicts(values, ranges_of(rows), scale(pitcher)))
    assert count.in_band == 12 and count.key_measures_in_band
    values[KEY_MEASURES[1]] = measure(KEY_MEASURES[1], 99.0)
    assert not band_count(band_verdicts(values, ranges_of(rows), scale(pitcher))).key_measures_in_band


def test_the_shipped_ranges_cover_every_measure_in_its_unit(pitcher):
    ranges = PublishedRanges.load()
    assert set(ranges.rows) == set(MEASURE_NAMES)
    units = {"elbow_varus_moment": "N m", "stride_length": "BH", "lead_grf_z_max": "BW"}
    s = scale(pitcher)
    for name, rows in ranges.rows.items():
        for r in rows:
            s.convert(r.mean, r.unit, units.get(name, r.unit))      # every unit converts to the measure's
            assert r.citation and r.label and r.level in ("PRO", "COL", "AM", "MIX", "ADULT", None)
    kageyama = next(r for r in ranges.rows["lead_grf_z_max"] if r.label == "Kageyama 2015")
    assert s.convert(kageyama.mean, kageyama.unit, "BW") == pytest.approx(1.96, abs=0.005)   # the md's "÷ g ≈ 1.96 BW"
    counted = {name for name, rows in ranges.rows.items() if any(ranges.counted(r) for r in rows)}
    assert counted == set(MEASURE_NAMES) - {"max_shoulder_external_rotation", "torso_lateral_tilt_br", "torso_anterior_tilt_br"}


# --- the run's outputs -------------------------------------------------------------------------
@pytest.fixture(scope="module")
def analysed(pitcher, muscles, base):
    tr, _ = base
    peak = dict(zip(pitcher.names, pitcher.peak_torques))
    return analyse(tr, in_process_elbow(pitcher, muscles), peak, pitcher.pitcher.reserve_coordinates)


def test_summary_report_and_figure_carry_the_measures(tmp_path, analysed):
    a = analysed
    summary = json.loads(json.dumps({"run_id": a.run_id, "request": {}, "case": {}, "files": {},
                                     "pitcher": {"height": 1.905, "body_mass": 97.5, "data_digest": "ab" * 32},
                                     "solver": {"status": "Solve_Succeeded", "converged": True, "iterations": 1, "wall_time": 1.0},
                                     "analysis": a.summary()}, allow_nan=False))
    entries = summary["analysis"]["measures"]
    assert list(entries) == list(MEASURE_NAMES)
    for name, e in entries.items():
        assert {"value", "unit", "in_band", "sources_in_band", "status", "bands"} <= set(e)
        assert e["status"] == a.verdicts[name].status
    text = report_text(tmp_path, summary, [])
    table = [line for line in text.splitlines() if line.startswith("| ") and line.split(" | ")[0][2:] in MEASURE_NAMES]
    assert [line.split(" | ")[0][2:] for line in table] == list(MEASURE_NAMES)
    stride = next(line for line in table if line.startswith("| stride_length |"))
    assert f"{a.measures['stride_length'].value:.3f} BH" in stride and "Giordano 2024 (COL): 1.41 ± 0.08 m" in stride
    assert "no counted source" in next(line for line in table if line.startswith("| torso_lateral_tilt_br |"))
    count = a.summary()["measures_in_band"]
    assert f"In band: {count['in_band']} of 13;" in text
    path = measures_figure({"run": a}, tmp_path / "pitch_measures.png")
    pixels = matplotlib.image.imread(path)
    assert pixels.ndim == 3 and pixels.shape[0] >= 800 and pixels.shape[1] >= 800 and pixels[..., :3].var() > 1e-3


def test_the_figure_marks_each_value_each_source_and_flags_what_is_outside(analysed):
    a = analysed
    fig = plot_measures({"run": a})
    gids = {artist.get_gid() for artist in fig.findobj() if artist.get_gid()}
    for name, verdict in a.verdicts.items():
        assert f"value/run/{name}" in gids
        assert all(f"band/{name}/{b.label}" in gids for b in verdict.bands)
        assert (f"flag/{name}" in gids) == (verdict.status != IN_BAND)
    flags = {t.get_gid(): t.get_text() for t in fig.findobj() if str(t.get_gid()).startswith("flag/")}
    for name, verdict in a.verdicts.items():
        if verdict.status == OUTSIDE:
            assert flags[f"flag/{name}"].startswith("OUTSIDE every counted band: run")
        if verdict.status == NO_SOURCE:
            assert flags[f"flag/{name}"] == "no counted source"
    assert any(v.status == OUTSIDE for v in a.verdicts.values())     # the synthetic pitch is no real one


def test_the_ucl_load_message_carries_the_measures(analysed):
    from pitch_interfaces.msg import UclLoad
    from pitch_model.node.ros_common import set_fields

    a = analysed
    msg = set_fields(UclLoad(), ucl_load_fields(a, "", a.headline()))
    assert [m.name for m in msg.measures] == list(MEASURE_NAMES)
    for m in msg.measures:
        assert m.value == pytest.approx(a.measures[m.name].value, nan_ok=True) and m.unit == a.measures[m.name].unit
        assert m.in_published_range == a.verdicts[m.name].in_band
