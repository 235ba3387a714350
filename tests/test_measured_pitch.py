"""Measured pitches in (pitch_optimizer.core.measured_pitch, pelvis_translation): Visual3D-style
joint-angle tables written from our own default reference and read back, the pelvis translations
solved by inverse kinematics on the model, bad input refused with what is at fault, and the
request fields that choose a pitch and a formulation. No third-party data: every table is ours."""
import argparse
import csv
import math

import numpy as np
import pytest
import yaml

from pitch_interfaces.srv import SolveCase
from pitch_model.core.dynamics import forward_kinematics
from pitch_optimizer.core.cases import RequestError, resolve
from pitch_optimizer.core.inverse_kinematics import KeyframeSolver
from pitch_optimizer.core.measured_pitch import (
    EVENTS, default_mapping_file, load_mapping, pitch_ids, read_visual3d_table, write_visual3d_table)
from pitch_optimizer.core.motion_files import ReferenceWarning, load_reference, write_mot
from pitch_optimizer.core.pelvis_translation import LEAD_FOOT
from pitch_optimizer.core.pipeline import case_values
from pitch_optimizer.core.reference import default_reference
from pitch_optimizer.core.reference_motion import TRANSLATIONS, ReferenceMotion
from pitch_optimizer.core.request_options import add_pitcher_arguments, add_request_arguments, request_argv
from pitch_optimizer.node.solve_client import request_of

pytestmark = pytest.mark.compute

LIMITS = {"mesh_intervals": 5, "max_iterations": 10, "max_wall_time": 10.0}
LEAD_LEG = ("hip_flexion_l", "hip_adduction_l", "hip_rotation_l", "knee_angle_l", "ankle_angle_l")


@pytest.fixture(scope="module")
def reference(pitcher):
    return default_reference(pitcher)


@pytest.fixture(scope="module")
def events(reference):
    """The default reference's events; its lead foot is planted from foot contact (fp = fc)."""
    return {**reference.events, "fp": reference.events["fc"]}


def _angles(names):
    return np.array([n not in TRANSLATIONS for n in names])


def _feet(model, q, frames=("rear_foot", *LEAD_FOOT)):
    return forward_kinematics(model, model.create_data(), np.atleast_2d(q), list(frames))[0]


@pytest.fixture(scope="module")
def exact(pitcher, reference, events):
    """The default reference with exact contacts (its own inverse kinematics leaves the feet up to
    1.2e-5 m off): the rear-foot point on its anchor, and from foot plant on the lead heel and toe
    where they were at foot plant, by Gauss-Newton on the pelvis translations and, after foot
    plant, the lead leg's five coordinates (9 point rows of rank 8 for 8 unknowns)."""
    names = pitcher.names
    solver = KeyframeSolver(pitcher, pitcher.lower, pitcher.upper)
    plant = int(np.searchsorted(reference.time, events["fp"] - 1e-12))
    rear = [("equal", "rear_foot", k, float(pitcher.rear_foot_anchor[k]), 1.0) for k in range(3)]
    q, lead = reference.q.copy(), []
    for k in range(len(q)):
        free = [names.index(n) for n in (*TRANSLATIONS, *(LEAD_LEG if lead else ()))]
        for _ in range(30):
            r, J = solver.residuals(q[k], {"coordinates": [], "segments": [], "points": rear + lead})
            step = np.linalg.lstsq(J[:, free], -r, rcond=None)[0]
            q[k, free] += step
            if np.abs(step).max() < 1e-14:
                break
        assert np.abs(solver.residuals(q[k], {"coordinates": [], "segments": [], "points": rear + lead})[0]).max() < 1e-12
        if k == plant:
            p = _feet(pitcher, q[k], LEAD_FOOT)[0]
            lead = [("equal", f, a, float(p[j, a]), 1.0) for j, f in enumerate(LEAD_FOOT) for a in range(3)]
    assert np.abs(q - reference.q).max() < 1e-3
    return ReferenceMotion(names, reference.time, q, reference.events)


def _read(path, model, **kwargs):
    return read_visual3d_table(path, model, **kwargs)


# -- round trips -------------------------------------------------------------------------------
def test_a_motion_with_exact_contacts_round_trips_all_34_coordinates_to_1e_9(pitcher, exact, events, tmp_path):
    path = write_visual3d_table(tmp_path / "pitch.csv", exact, None, "1", events)
    back = _read(path, pitcher)
    assert back.names == pitcher.names and back.warnings == ()
    assert np.abs(back.time - exact.time).max() < 1e-12
    assert np.abs(back.q - exact.q).max() < 1e-9          # translations recovered by the inverse kinematics
    assert dict(back.events) == pytest.approx(events, abs=1e-12)
    assert back.source == f"{path} (pitch 1)"


def test_the_default_reference_round_trips_its_angles_exactly_and_its_translations_within_its_own_contact_error(
        pitcher, reference, events, tmp_path):
    back = _read(write_visual3d_table(tmp_path / "pitch.csv", reference, None, "1", events), pitcher)
    angles = _angles(pitcher.names)
    assert np.abs(back.q[:, angles] - reference.q[:, angles]).max() < 1e-9
    # The default reference's feet are up to 1.2e-5 m off their contacts; the IK's translations stay that close.
    assert np.abs(back.q[:, ~angles] - reference.q[:, ~angles]).max() < 3e-5
    assert set(back.events) == set(EVENTS) and back.events["mkh"] == 0.0 and back.end == back.events["br"]


def test_the_solved_translations_pin_the_rear_foot_and_hold_the_lead_foot_after_foot_plant(pitcher, reference, events,
                                                                                          tmp_path):
    back = _read(write_visual3d_table(tmp_path / "pitch.csv", reference, None, "1", events), pitcher)
    p = _feet(pitcher, back.q)
    plant = int(np.searchsorted(back.time, back.events["fp"] - 1e-12))
    assert np.abs(p[:plant + 1, 0] - pitcher.rear_foot_anchor).max() < 1e-12   # before foot plant: the rear foot alone
    held = p[plant, 1:]
    # After it: equal-weight least squares of three points that share one translation Jacobian, so
    # at the optimum the three errors sum to zero on each axis; each stays within the reference's own.
    errors = np.concatenate([p[plant:, :1] - pitcher.rear_foot_anchor, p[plant:, 1:] - held], axis=1)
    assert np.abs(errors.sum(axis=1)).max() < 1e-12
    assert np.abs(errors).max() < 3e-5


def test_a_longer_recording_is_cut_at_peak_knee_height_and_release(pitcher, exact, tmp_path):
    t = exact.time
    inner = {"mkh": t[1], "fc": t[7], "fp": t[8], "mer": t[12], "br": t[-2]}    # events on samples
    back = _read(write_visual3d_table(tmp_path / "on.csv", exact, None, "1", inner), pitcher)
    angles = _angles(pitcher.names)
    assert back.time[0] == 0.0 and np.abs(back.time - (t[1:-1] - t[1])).max() < 1e-12
    assert np.abs(back.q[:, angles] - exact.q[1:-1, angles]).max() < 1e-12
    assert back.events == pytest.approx({e: v - t[1] for e, v in inner.items()}, abs=1e-12)
    between = {**inner, "mkh": 0.5 * (t[1] + t[2]), "br": 0.5 * (t[-2] + t[-1])}   # events between samples
    back = _read(write_visual3d_table(tmp_path / "between.csv", exact, None, "1", between), pitcher)
    assert back.time[0] == 0.0 and back.end == pytest.approx(between["br"] - between["mkh"], abs=1e-12)
    assert np.abs(back.q[1:-1, angles] - exact.q[2:-1, angles]).max() < 1e-12
    for end, (a, b) in ((back.q[0], exact.q[1:3]), (back.q[-1], exact.q[-2:])):   # interpolated, shape-preserving
        low, high = np.minimum(a, b)[angles] - 1e-12, np.maximum(a, b)[angles] + 1e-12
        assert np.all(end[angles] >= low) and np.all(end[angles] <= high)


def test_samples_after_release_are_kept_up_to_a_margin_with_the_events_unchanged(pitcher, exact, tmp_path):
    t, angles = exact.time, _angles(pitcher.names)
    inner = {"mkh": t[1], "fc": t[7], "fp": t[8], "mer": t[12], "br": t[-4]}    # three samples after release
    path = write_visual3d_table(tmp_path / "long.csv", exact, None, "1", inner)
    tracked = _read(path, pitcher)                                               # the default: mkh to br
    assert tracked.end == pytest.approx(t[-4] - t[1], abs=1e-12)
    margin = 0.5 * (t[-2] + t[-1]) - t[-4]                                       # reaches two of them
    back = load_reference(path, pitcher, after_release=margin)
    assert np.abs(back.time - (t[1:-1] - t[1])).max() < 1e-12
    assert np.abs(back.q[:, angles] - exact.q[1:-1, angles]).max() < 1e-12
    assert dict(back.events) == pytest.approx(dict(tracked.events), abs=1e-12)
    assert np.abs(back.q[:tracked.time.size] - tracked.q).max() < 1e-9
    _edit(path, _set("elbow_angle_x", len(t) - 2, "nan"))                       # lost after release: kept up to it
    assert _read(path, pitcher, after_release=margin).end == pytest.approx(t[-3] - t[1], abs=1e-12)
    with pytest.raises(ValueError, match="after_release must be at least 0 s"):
        _read(path, pitcher, after_release=-0.1)


def _other_mapping(tmp_path):
    """The shipped mapping with every sign flipped, offsets, other column names and a sample-rate
    column instead of a time column."""
    spec = yaml.safe_load(default_mapping_file().read_text())
    spec.update(pitch_id="session_pitch", time=None, sample_rate="rate_hz",
                events={"mkh": "PKH", "fc": "FP_10", "fp": "FP_100", "mer": "MER", "br": "BR"})
    spec["angles"] = {f"lab_{c}": e if e is None else {**e, "scale": -2.0 * e["scale"], "offset": 7.5}
                      for c, e in spec["angles"].items()}
    path = tmp_path / "lab_mapping.yaml"
    path.write_text(yaml.safe_dump(spec))
    return path


def test_a_second_mapping_with_other_names_signs_offsets_and_a_sample_rate_gives_the_same_coordinates(
        pitcher, exact, events, tmp_path):
    uniform = exact.resampled(71)                              # 100 Hz over the 0.7 s
    on_grid = {**events, "fc": 0.55, "fp": 0.56}
    ours = _read(write_visual3d_table(tmp_path / "ours.csv", uniform, None, "p", on_grid), pitcher)
    mapping = _other_mapping(tmp_path)
    path = write_visual3d_table(tmp_path / "lab.csv", uniform, mapping, "p", on_grid)
    with open(path, newline="") as stream:
        header = next(csv.reader(stream))
    assert "lab_shoulder_angle_z" in header and "rate_hz" in header and "time" not in header
    theirs = _read(path, pitcher, mapping=mapping)
    assert np.abs(theirs.time - uniform.time).max() < 1e-12
    assert np.abs(theirs.q - ours.q).max() < 1e-9
    assert dict(theirs.events) == pytest.approx(dict(ours.events), abs=1e-12)


def test_several_pitches_in_one_file_are_read_by_their_id(pitcher, exact, events, tmp_path):
    path = tmp_path / "session.csv"
    write_visual3d_table(path, exact, None, "a", events)
    later = ReferenceMotion(exact.names, exact.time + 3.0, exact.q)   # a second pitch, later in the session
    write_visual3d_table(path, later, None, "b", {e: v + 3.0 for e, v in events.items()}, append=True)
    assert pitch_ids(path) == ("a", "b")
    a, b = _read(path, pitcher, pitch_id="a"), load_reference(path, pitcher, pitch_id="b")
    assert np.abs(a.q - b.q).max() < 1e-12 and np.abs(a.time - b.time).max() < 1e-12
    with pytest.raises(ValueError, match=r"holds 2 pitches; choose one \(pitch_id\)"):
        _read(path, pitcher)


# -- what the reader changes, with a warning ---------------------------------------------------------
def test_a_coordinate_no_column_gives_is_filled_from_the_initial_pose_with_a_warning(pitcher, exact, events, tmp_path):
    spec = yaml.safe_load(default_mapping_file().read_text())
    spec["angles"]["elbow_angle_z"] = None                     # a lab without forearm pronation
    mapping = tmp_path / "no_pro_sup.yaml"
    mapping.write_text(yaml.safe_dump(spec))
    path = write_visual3d_table(tmp_path / "pitch.csv", exact, None, "1", events)   # the column is there, unused
    with pytest.warns(ReferenceWarning, match="filled from the initial pose.*pro_sup_r"):
        back = _read(path, pitcher, mapping=mapping)
    i = pitcher.names.index("pro_sup_r")
    assert np.all(back.q[:, i] == pitcher.initial_pose[i]) and len(back.warnings) == 1


def test_angles_outside_the_bounds_are_clipped_with_a_warning_naming_them(pitcher, exact, events, tmp_path):
    q = exact.q.copy()
    i, j = pitcher.names.index("elbow_flexion_r"), pitcher.names.index("knee_angle_l")
    q[5, i] = math.radians(140.0)                               # Appendix A: elbow flexion at most 130 deg
    q[9, j] = math.radians(15.0)                                # knee extension at most 10 deg
    path = write_visual3d_table(tmp_path / "wild.csv", ReferenceMotion(exact.names, exact.time, q), None, "1", events)
    with pytest.warns(ReferenceWarning) as caught:
        back = _read(path, pitcher)
    text = " ".join(str(w.message) for w in caught)
    assert "clipped" in text and "elbow_flexion_r (by up to 10 deg, 1 samples)" in text and "knee_angle_l" in text
    assert back.q[5, i] == pytest.approx(pitcher.upper[i]) and back.q[9, j] == pytest.approx(pitcher.upper[j])


def test_unknown_columns_are_ignored_with_a_warning(pitcher, exact, events, tmp_path):
    path = write_visual3d_table(tmp_path / "pitch.csv", exact, None, "1", events)
    _edit(path, lambda header, rows: ([*header, "ball_speed"], [[*r, "40.0"] for r in rows]))
    with pytest.warns(ReferenceWarning, match=r"ignored columns \d+ \(not in"):   # by number: no file text in a note
        _read(path, pitcher)


# -- bad input ---------------------------------------------------------------------------------------
def _edit(path, change):
    """Rewrite the CSV at ``path`` with ``change(header, rows) -> (header, rows)``."""
    with open(path, newline="") as stream:
        header, *rows = list(csv.reader(stream))
    header, rows = change(header, rows)
    with open(path, "w", newline="") as stream:
        csv.writer(stream).writerows([header, *rows])


def _drop(column):
    def change(header, rows):
        k = header.index(column)
        return header[:k] + header[k + 1:], [r[:k] + r[k + 1:] for r in rows]
    return change


def _set(column, row, value):
    def change(header, rows):
        for r in (rows if row is None else [rows[row]]):
            r[header.index(column)] = value
        return header, rows
    return change


@pytest.mark.parametrize("change, message", [
    (_drop("elbow_angle_x"), r"missing columns \['elbow_angle_x'\]"),
    (_drop("pitch_id"), r"missing columns \['pitch_id'\]"),
    (_drop("fp_time"), r"missing columns \['fp_time'\]"),
    (_drop("time"), r"missing columns \['time'\]"),
    (_set("mer_time", None, "0.75"), r"pitch '1': events out of order \(.*mer_time \.\. br_time\)"),
    (_set("fc_time", None, "0.6"), r"pitch '1': events out of order"),
    (_set("elbow_angle_x", 4, "nan"), r"line 6: column 'elbow_angle_x' is NaN \(pitch '1'"),
    (_set("wrist_angle_y", 2, ""), r"line 4: column 'wrist_angle_y' is NaN"),
    (_set("shoulder_angle_z", 3, "abc"), r"line 5: column 'shoulder_angle_z' is not a number$"),
    (_set("br_time", 6, "0.69"), r"line 8: column 'br_time' of pitch '1' differs from its first row"),
    (_set("pkh_time", 2, "nan"), r"line 4: column 'pkh_time' of pitch '1' is not a finite number"),
    (_set("time", 3, "0.1"), r"line 5: the time is not finite and increasing"),
    (_set("br_time", None, "0.8"), r"lie outside its samples"),
])
def test_bad_tables_are_refused_naming_the_column_line_or_pitch(pitcher, exact, events, tmp_path, change, message):
    path = write_visual3d_table(tmp_path / "bad.csv", exact, None, "1", events)
    _edit(path, change)
    with pytest.raises(ValueError, match=message):
        load_reference(path, pitcher)


def test_a_pitch_id_not_in_the_file_is_refused_naming_it(pitcher, exact, events, tmp_path):
    path = write_visual3d_table(tmp_path / "pitch.csv", exact, None, "1", events)
    with pytest.raises(ValueError, match=r"no pitch '7' among its 1 pitch\(es\)$"):
        load_reference(path, pitcher, pitch_id="7")
    mot = write_mot(tmp_path / "ref.mot", exact)
    with pytest.raises(ValueError, match="not a measured-pitch table"):
        load_reference(mot, pitcher, pitch_id="1")


@pytest.mark.parametrize("edit, message", [
    (lambda s: s.update(angle_unit="grad"), "angle_unit"),
    (lambda s: s.update(sample_rate="rate"), "exactly one of a time column and a sample_rate column"),
    (lambda s: s["events"].pop("fp"), "events must give a column"),
    (lambda s: s["angles"].update(extra={"coordinate": "pelvis_ty"}), "solved, not read"),
    (lambda s: s["angles"].update(extra={"coordinate": "elbow_flexion_r"}), "both give elbow_flexion_r"),
    (lambda s: s["angles"].update(extra={"coordinate": "pro_sup_r", "scale": 0.0}), "non-zero scale"),
])
def test_bad_mappings_are_refused(tmp_path, edit, message):
    spec = yaml.safe_load(default_mapping_file().read_text())
    edit(spec)
    path = tmp_path / "mapping.yaml"
    path.write_text(yaml.safe_dump(spec))
    with pytest.raises(ValueError, match=message):
        load_mapping(path)


def test_the_shipped_mapping_gives_every_angle_of_the_model_once(pitcher):
    mapping = load_mapping()
    given = sorted(c for c, _, _ in mapping.given.values())
    assert given == sorted(n for n in pitcher.names if n not in TRANSLATIONS)
    assert set(mapping.events) == set(EVENTS) and "references" in yaml.safe_load(default_mapping_file().read_text())


# -- the measured pitch as the case's reference ----------------------------------------------------
def test_a_measured_pitch_starts_the_motion_at_its_pose_at_peak_knee_height(pitcher, reference, exact, events, tmp_path):
    inner = {**events, "mkh": exact.time[1]}
    measured = _read(write_visual3d_table(tmp_path / "pitch.csv", exact, None, "1", inner), pitcher)
    spec = resolve(1, {}, LIMITS)
    values = case_values(spec, measured)
    assert np.array_equal(values["start_pose"], measured.q[0]) and not np.allclose(measured.q[0], pitcher.initial_pose)
    assert values["reference_time"][0] == 0.0 and values["reference_duration"] == measured.duration
    assert np.array_equal(case_values(spec, reference)["start_pose"], pitcher.initial_pose)
    plain = ReferenceMotion(reference.names, reference.time + 0.2, reference.q)   # a .mot: no events, not from 0
    values = case_values(spec, plain)
    assert values["start_pose"] is None and values["reference_time"][0] == 0.0
    assert values["reference_duration"] == pytest.approx(reference.duration)


def test_pitch_id_and_formulation_travel_from_the_options_to_the_request_and_the_case(tmp_path):
    job = argparse.ArgumentParser()                        # the main job's options ...
    add_request_arguments(job, several_cases=True)
    add_pitcher_arguments(job, "choose")
    options = job.parse_args(["--case", "1", "3", "--pitch-id", "1623_3", "--formulation", "paper"])
    client = argparse.ArgumentParser()                     # ... become the solve client's, case by case
    add_request_arguments(client)
    request = request_of(client.parse_args(request_argv(options, 3, options.budget[0])))
    assert isinstance(request, SolveCase.Request)
    assert (request.case_id, request.pitch_id, request.formulation) == (3, "1623_3", "paper")
    assert request_of(client.parse_args(["--case", "1"])).pitch_id == "" == request_of(client.parse_args([])).formulation
    fields = {k: getattr(request, k) for k in ("formulation", "pitch_id", "mesh_intervals")}
    assert resolve(3, fields, LIMITS).formulation == "paper"
    with pytest.raises(RequestError, match="formulation must be one of"):
        resolve(1, {"formulation": "no_such_formulation"}, LIMITS)
