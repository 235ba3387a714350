"""The trajectory record (pitch_model.core.trajectory): its message, solution file and
recording mappings give back the same record; the pitcher identity; atomic writes."""
import dataclasses
import json
import os

import numpy as np
import pytest

from pitch_model.core.files import write_atomically
from pitch_model.core.muscles import MuscleSet
from pitch_model.core.pitcher_data import default_data_file
from pitch_model.core.pitcher_identity import PitcherIdentity, data_digest
from pitch_model.core.trajectory import NOT_PLAYED, Trajectory, TrajectoryError
from pitch_samples import synthetic_trajectory, trajectory_message_of

pytestmark = pytest.mark.compute


@pytest.fixture(scope="module")
def record(pitcher):
    return synthetic_trajectory(pitcher, MuscleSet.build(pitcher), n=12)


def assert_same(a: Trajectory, b: Trajectory, time_atol: float = 0.0):
    for field in dataclasses.fields(Trajectory):
        x, y = getattr(a, field.name), getattr(b, field.name)
        if isinstance(x, np.ndarray):
            np.testing.assert_allclose(y, x, rtol=0, atol=time_atol if field.name == "time" else 0, err_msg=field.name)
        else:
            assert x == y, field.name


def test_the_solution_file_gives_back_the_record_exactly(record, tmp_path):
    path = record.save(tmp_path / "solution.npz")
    assert_same(record, Trajectory.load(path))
    assert os.listdir(tmp_path) == ["solution.npz"]


def test_a_solution_file_written_before_the_forward_play_reads_as_not_played(record, tmp_path):
    path = record.save(tmp_path / "solution.npz")
    with np.load(path) as npz:
        arrays = dict(npz)
    summary = json.loads(str(arrays.pop("summary")))
    del summary["played_ball_speed"]
    np.savez(path, summary=json.dumps(summary), **arrays)
    assert np.isnan(Trajectory.load(path).played_ball_speed)
    assert np.isnan(NOT_PLAYED)


def test_the_message_gives_back_the_record_with_time_to_the_nanosecond(record):
    msg = trajectory_message_of(record, stamp_ns=1_700_000_000_123_456_789)
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (1_700_000_000, 123_456_789)
    assert msg.pitcher.data_digest == record.pitcher.data_digest and msg.case_yaml == record.case_yaml
    assert_same(record, Trajectory.from_message(msg), time_atol=1e-9)


def test_the_message_fields_are_plain_data_for_the_cdr_writer(record):
    fields = record.message_fields(0)
    def plain(value):
        if isinstance(value, dict):
            return all(plain(v) for v in value.values())
        if isinstance(value, list):
            return all(plain(v) for v in value)
        return isinstance(value, (str, bool, int, float))
    assert plain(fields)
    assert len(fields["joints"]["points"]) == record.n_samples and len(fields["contact_forces"]) == record.contact_forces.size


def test_a_record_of_inconsistent_sizes_is_refused(record):
    fields = {f.name: getattr(record, f.name) for f in dataclasses.fields(record)}
    with pytest.raises(TrajectoryError, match="ball_velocity has"):
        Trajectory.from_flat(**{**fields, "ball_velocity": record.ball_velocity[:, :2]})


def test_the_identity_names_the_data_files_height_and_mass(pitcher, tmp_path):
    ours = PitcherIdentity.of(pitcher)
    assert (ours.height, ours.body_mass) == (pitcher.pitcher.height, pitcher.pitcher.body_mass)
    copy = tmp_path / "pitcher.yaml"
    copy.write_bytes(default_data_file().read_bytes())
    assert data_digest(copy) == ours.data_digest                 # the content counts, not the path
    copy.write_bytes(default_data_file().read_bytes() + b"\n# another pitcher\n")
    assert data_digest(copy) != ours.data_digest
    assert not ours.same_as(dataclasses.replace(ours, body_mass=85.0))
    assert ours.same_as(PitcherIdentity.from_fields(ours.fields()))


def test_a_failed_atomic_write_leaves_the_earlier_file_and_no_partial(tmp_path):
    target = tmp_path / "file.bin"
    write_atomically(target, lambda stream: stream.write(b"first"))

    def broken(stream):
        stream.write(b"half")
        raise OSError("disk full")

    with pytest.raises(OSError, match="disk full"):
        write_atomically(target, broken)
    assert target.read_bytes() == b"first" and os.listdir(tmp_path) == ["file.bin"]
