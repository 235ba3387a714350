"""Measured pitches in (no ROS): Visual3D-style full-signal joint-angle tables (CSV) read into a
:class:`.reference_motion.ReferenceMotion` from peak knee height to ball release (optionally a
margin past release), and written from one.

A table has one row per sample: a pitch-id column (several pitches per file), a time column (s)
or a sample-rate column (Hz), per pitch the times (s) of peak knee height, foot contact, foot
plant, maximum external rotation and ball release (repeated on each of its rows), and joint
angles ``<joint>_angle_x|y|z``. Which column gives which coordinate, with which sign and
offset, is data: a mapping file (``data/visual3d_mapping.yaml`` ships; docs/measured-pitches.md).
The tables carry no pelvis translations: :mod:`.pelvis_translation` solves them on the model.
"""
from __future__ import annotations

import csv
import dataclasses
import io
import math
import os
import pathlib
import warnings

import numpy as np
import yaml

from pitch_model.core.files import write_text_atomically
from pitch_model.core.share import package_data_file

from .pelvis_translation import solve_pelvis_translations
from .reference_motion import TRANSLATIONS, ReferenceMotion
from .reference_notes import ReferenceWarning, clip_to_bounds, column_names

EVENTS = ("mkh", "fc", "fp", "mer", "br")   # ours, in the order a pitch has them (fc may equal fp)
UNITS = {"deg": math.pi / 180.0, "rad": 1.0}
TIME_SLACK = 1e-9                           # s: an event this close to a sample is at that sample


def default_mapping_file() -> pathlib.Path:
    """The installed visual3d_mapping.yaml, or the source tree's."""
    return package_data_file("pitch_optimizer", "visual3d_mapping.yaml", __file__)


@dataclasses.dataclass(frozen=True)
class Visual3DMapping:
    """A mapping file: the table's columns and what each gives (see data/visual3d_mapping.yaml)."""

    source: str                                     # the file it was read from
    pitch_id: str                                   # column of the pitch ids
    time: str | None                                # column of the sample times (s), or
    sample_rate: str | None                         # column of the sample rate (Hz)
    events: dict[str, str]                          # EVENTS -> column (s)
    angles: dict[str, tuple[str, float, float] | None]   # column -> (coordinate, scale, offset in
                                                    # angle_unit), None: the model has no coordinate for it
    unit: float                                     # rad per angle_unit

    @property
    def given(self) -> dict[str, tuple[str, float, float]]:
        """The angle columns that give a coordinate."""
        return {column: entry for column, entry in self.angles.items() if entry is not None}

    @property
    def required(self) -> tuple[str, ...]:
        """The columns a table must have."""
        return (self.pitch_id, self.time or self.sample_rate, *self.events.values(), *self.given)

    @property
    def known(self) -> frozenset[str]:
        """Every column the mapping names."""
        return frozenset((*self.required, *self.angles))

    @property
    def own(self) -> frozenset[str]:
        """The columns that make a table one of this mapping's: all but the time or sample rate."""
        return frozenset((self.pitch_id, *self.events.values(), *self.angles))


def load_mapping(path=None) -> Visual3DMapping:
    """The mapping file at ``path`` (None: the shipped one), checked (ValueError says what is wrong)."""
    path = pathlib.Path(path or default_mapping_file())
    with open(path, encoding="utf-8") as stream:
        spec = yaml.safe_load(stream) or {}
    where = f"mapping {path}"
    if spec.get("angle_unit") not in UNITS:
        raise ValueError(f"{where}: angle_unit must be one of {sorted(UNITS)}, got {spec.get('angle_unit')!r}")
    if not spec.get("pitch_id"):
        raise ValueError(f"{where}: no pitch_id column")
    if bool(spec.get("time")) == bool(spec.get("sample_rate")):
        raise ValueError(f"{where}: name exactly one of a time column and a sample_rate column")
    events = dict(spec.get("events") or {})
    if set(events) != set(EVENTS) or not all(isinstance(c, str) and c for c in events.values()):
        raise ValueError(f"{where}: events must give a column for each of {list(EVENTS)}, got {events}")
    angles, given = {}, {}
    for column, entry in dict(spec.get("angles") or {}).items():
        if entry is None:
            angles[str(column)] = None
            continue
        try:
            coordinate, scale, offset = str(entry["coordinate"]), float(entry.get("scale", 1.0)), float(entry.get("offset", 0.0))
        except (TypeError, KeyError, ValueError) as error:
            raise ValueError(f"{where}: angle {column!r} must be null or {{coordinate, scale, offset}}, got {entry!r}") from error
        if coordinate in TRANSLATIONS:
            raise ValueError(f"{where}: angle {column!r} gives {coordinate}; the pelvis translations are solved, not read")
        if not (math.isfinite(scale) and scale != 0.0 and math.isfinite(offset)):
            raise ValueError(f"{where}: angle {column!r} needs a finite non-zero scale and a finite offset")
        if coordinate in given:
            raise ValueError(f"{where}: columns {given[coordinate]!r} and {column!r} both give {coordinate}")
        given[coordinate] = column
        angles[str(column)] = (coordinate, scale, offset)
    if not given:
        raise ValueError(f"{where}: no angle column gives a coordinate")
    return Visual3DMapping(str(path), str(spec["pitch_id"]), spec.get("time") or None, spec.get("sample_rate") or None,
                           events, angles, UNITS[spec["angle_unit"]])


def _mapping(mapping) -> Visual3DMapping:
    return mapping if isinstance(mapping, Visual3DMapping) else load_mapping(mapping)


def _rows(path: pathlib.Path):
    """(header, [(line number, cells)]) of a CSV file; blank lines and '#' comments skipped."""
    with open(path, newline="", encoding="utf-8", errors="replace") as stream:
        content = [(n, [c.strip() for c in row]) for n, row in enumerate(csv.reader(stream), start=1)
                   if any(c.strip() for c in row) and not row[0].lstrip().startswith("#")]
    if not content:
        raise ValueError(f"{path}: empty table")
    header = content[0][1]
    if len(set(header)) != len(header):
        raise ValueError(f"{path}: columns {column_names(header, [j for j, c in enumerate(header) if header.count(c) > 1])} repeat a label")
    for number, cells in content[1:]:
        if len(cells) != len(header):
            raise ValueError(f"{path}, line {number}: {len(cells)} values for {len(header)} columns")
    return header, content[1:]


def is_table(path, mapping=None) -> bool:
    """Whether the CSV file at ``path`` is a measured-pitch table: its header names the pitch-id,
    an event or an angle column of ``mapping`` (a mapping file's path, None: the shipped one)."""
    with open(path, newline="", encoding="utf-8", errors="replace") as stream:
        header = next((row for row in csv.reader(stream) if any(c.strip() for c in row)
                       and not row[0].lstrip().startswith("#")), [])
    return bool({c.strip() for c in header} & _mapping(mapping).own)


def _pitches(path, header, rows, mapping: Visual3DMapping) -> dict[str, list]:
    """pitch id -> its rows, in file order; ValueError naming the missing columns."""
    missing = [c for c in mapping.required if c not in header]
    if missing:
        raise ValueError(f"{path}: missing columns {missing} (named by {mapping.source})")
    column = header.index(mapping.pitch_id)
    pitches: dict[str, list] = {}
    for number, cells in rows:
        if not cells[column]:
            raise ValueError(f"{path}, line {number}: no pitch id in column {mapping.pitch_id!r}")
        pitches.setdefault(cells[column], []).append((number, cells))
    if not pitches:
        raise ValueError(f"{path}: no samples")
    return pitches


def pitch_ids(path, mapping=None) -> tuple[str, ...]:
    """The pitch ids of the table at ``path``, in file order."""
    mapping = _mapping(mapping)
    header, rows = _rows(pathlib.Path(path))
    return tuple(_pitches(path, header, rows, mapping))


def choose_pitch(ids, pitch_id: str, path) -> str:
    """``pitch_id`` if the file holds it, else (empty) the file's only pitch; ValueError otherwise."""
    if pitch_id:
        if pitch_id not in ids:
            raise ValueError(f"{path}: no pitch {pitch_id!r} among its {len(ids)} pitch(es)")
        return pitch_id
    if len(ids) != 1:
        raise ValueError(f"{path}: the file holds {len(ids)} pitches; choose one (pitch_id)")
    return ids[0]


def _column(path, rows, header, name) -> np.ndarray:
    """Column ``name`` of ``rows`` as numbers (an empty cell or 'nan' is NaN)."""
    j = header.index(name)
    values = np.empty(len(rows))
    for k, (number, cells) in enumerate(rows):
        try:
            values[k] = float(cells[j]) if cells[j] else math.nan
        except ValueError:
            raise ValueError(f"{path}, line {number}: column {name!r} is not a number") from None
    return values


def _per_pitch(path, rows, header, name, pid) -> float:
    """The one value of column ``name`` over a pitch's rows (events, sample rate)."""
    values = _column(path, rows, header, name)
    for (number, _), value in zip(rows, values):
        if not math.isfinite(value):
            raise ValueError(f"{path}, line {number}: column {name!r} of pitch {pid!r} is not a finite number")
        if value != values[0]:
            raise ValueError(f"{path}, line {number}: column {name!r} of pitch {pid!r} differs from its first row "
                             "(one value per pitch)")
    return float(values[0])


def _events(path, rows, header, mapping: Visual3DMapping, pid) -> dict[str, float]:
    """EVENTS -> s of one pitch, checked: one number per pitch, in the order of a pitch."""
    events = {e: _per_pitch(path, rows, header, c, pid) for e, c in mapping.events.items()}
    order = [events[e] for e in EVENTS]
    if not all(a < b if k != 1 else a <= b for k, (a, b) in enumerate(zip(order, order[1:]))):
        stated = " .. ".join(mapping.events[e] for e in EVENTS)
        raise ValueError(f"{path}, pitch {pid!r}: events out of order ({stated}); a pitch has pkh < fc <= fp < mer < br")
    return events


def _times(path, rows, header, mapping: Visual3DMapping, pid) -> np.ndarray:
    """The sample times (s) of one pitch: its time column, or its row index over its sample rate."""
    if mapping.time:
        time = _column(path, rows, header, mapping.time)
    else:
        rate = _per_pitch(path, rows, header, mapping.sample_rate, pid)
        if rate <= 0.0:
            raise ValueError(f"{path}, pitch {pid!r}: the sample rate in column {mapping.sample_rate!r} must be positive")
        time = np.arange(len(rows)) / rate
    for k in range(len(rows)):
        if not math.isfinite(time[k]) or (k and time[k] <= time[k - 1]):
            raise ValueError(f"{path}, line {rows[k][0]}: the time is not finite and increasing in pitch {pid!r}")
    return time


def _between(path, rows, header, mapping: Visual3DMapping, pid, time, start, end, model):
    """(t, q) from ``start`` to ``end`` (s): the mapped angles (rad; the rest of q from the initial
    pose) of the samples in between as they are, and at the two ends the sample there or one
    interpolated (C2, ReferenceMotion) from the samples around it. ValueError for a NaN angle."""
    if start < time[0] - TIME_SLACK or end > time[-1] + TIME_SLACK:
        raise ValueError(f"{path}, pitch {pid!r}: events {mapping.events['mkh']} .. {mapping.events['br']} "
                         "lie outside its samples")
    first = int(np.searchsorted(time, start + TIME_SLACK, side="right")) - 1   # the last sample at or before start
    last = int(np.searchsorted(time, end - TIME_SLACK, side="left"))           # the first at or after end
    window, t = rows[first:last + 1], time[first:last + 1]
    names = tuple(model.names)
    q = np.tile(np.asarray(model.initial_pose, dtype=float), (len(window), 1))
    for column, (coordinate, scale, offset) in mapping.given.items():
        values = _column(path, window, header, column)
        bad = np.where(~np.isfinite(values))[0]
        if bad.size:
            raise ValueError(f"{path}, line {window[bad[0]][0]}: column {column!r} is NaN (pitch {pid!r}, between its "
                             f"{mapping.events['mkh']} and {mapping.events['br']})")
        q[:, names.index(coordinate)] = (scale * values + offset) * mapping.unit
    inside = (t > start + TIME_SLACK) & (t < end - TIME_SLACK)
    ends = ReferenceMotion(names, t, q).at([start, end])[0]
    q = np.vstack([q[:1] if abs(t[0] - start) <= TIME_SLACK else ends[:1], q[inside],
                   q[-1:] if abs(t[-1] - end) <= TIME_SLACK else ends[1:]])
    return np.concatenate([[start], t[inside], [end]]), q


def _release_end(path, rows, header, mapping: Visual3DMapping, time, release: float, margin: float) -> float:
    """The end (s) of a read that keeps ``margin`` s past ``release``: the last sample within it
    before the first one after release with a NaN angle; ``release`` if there is none."""
    after = np.flatnonzero((time > release + TIME_SLACK) & (time <= release + margin + TIME_SLACK))
    if not after.size:
        return release
    kept = [rows[k] for k in after]
    finite = np.all([np.isfinite(_column(path, kept, header, column)) for column in mapping.given], axis=0)
    good = after if finite.all() else after[:int(np.argmin(finite))]
    return float(time[good[-1]]) if good.size else release


def read_visual3d_table(path, model, pitch_id: str = "", mapping=None, after_release: float = 0.0) -> ReferenceMotion:
    """Pitch ``pitch_id`` (empty: the file's only one) of the table at ``path`` as a
    :class:`ReferenceMotion` of ``model`` (a :class:`pitch_model.core.model.PitcherModel`) from
    peak knee height (t = 0) to ball release: the 34 coordinates (rad, m), events mkh, fc, fp, mer
    and br (s). ``mapping``: a mapping file's path (None: the shipped one). ``after_release`` (s,
    default 0): also keep the samples up to that long after release (up to the first with a NaN
    angle), e.g. for a filter; the events are unchanged, so the motion then ends after br.

    The samples between the two events are taken as they are; an event between two samples is
    interpolated (C2, :class:`ReferenceMotion`). Coordinates the mapping does not give come from
    the initial pose, unknown columns are ignored, values outside Appendix A's bounds are clipped:
    each is listed in ``warnings`` and issued as a :class:`ReferenceWarning`. The pelvis
    translations are solved by :func:`.pelvis_translation.solve_pelvis_translations` (the lead
    foot held from the first sample at or after foot plant). Bad input (missing columns, a pitch
    id not in the file, events out of order, NaN samples between the events, time not
    increasing, a negative ``after_release``) raises ValueError naming the column, line or pitch
    at fault."""
    path = pathlib.Path(path)
    if not after_release >= 0.0:
        raise ValueError(f"after_release must be at least 0 s, got {after_release!r}")
    mapping = _mapping(mapping)
    names = tuple(model.names)
    for column, (coordinate, _, _) in mapping.given.items():
        if coordinate not in names:
            raise ValueError(f"mapping {mapping.source}: {column!r} gives {coordinate!r}, not a coordinate of the model")
    if not path.is_file():
        raise ValueError(f"{path}: no such file")
    header, rows = _rows(path)
    pitches = _pitches(path, header, rows, mapping)
    pid = choose_pitch(tuple(pitches), pitch_id, path)
    rows = pitches[pid]
    if len(rows) < 2:
        raise ValueError(f"{path}, pitch {pid!r}: {len(rows)} sample(s); a pitch needs at least 2")
    events = _events(path, rows, header, mapping, pid)
    start, time = events["mkh"], _times(path, rows, header, mapping, pid)
    end = _release_end(path, rows, header, mapping, time, events["br"], after_release) if after_release else events["br"]
    t, q = _between(path, rows, header, mapping, pid, time, start, end, model)
    t = t - start

    notes = []
    unknown = [j for j, c in enumerate(header) if c not in mapping.known]
    if unknown:
        notes.append(f"ignored columns {column_names(header, unknown)} (not in {pathlib.Path(mapping.source).name})")
    given = {coordinate for coordinate, _, _ in mapping.given.values()}
    missing = [n for n in names if n not in given and n not in TRANSLATIONS]
    if missing:
        notes.append(f"filled from the initial pose (no column gives them): {missing}")
    q, clipped = clip_to_bounds(q, names, model.lower, model.upper)
    notes += [clipped] if clipped else []
    plant = int(np.searchsorted(t, events["fp"] - start - TIME_SLACK, side="left"))
    q, clipped = clip_to_bounds(solve_pelvis_translations(model, q, plant), names, model.lower, model.upper)
    notes += [f"{clipped} (solved pelvis translations)"] if clipped else []
    for note in notes:
        warnings.warn(f"{path.name}, pitch {pid}: {note}", ReferenceWarning, stacklevel=2)
    return ReferenceMotion(names, t, q, events={e: events[e] - start for e in EVENTS}, warnings=tuple(notes),
                           source=f"{path} (pitch {pid})")


def write_visual3d_table(path, motion: ReferenceMotion, mapping, pitch_id: str, events, append: bool = False) -> pathlib.Path:
    """Write ``motion`` as pitch ``pitch_id`` of a table in ``mapping``'s columns (a mapping
    file's path; None: the shipped one); ``events``: EVENTS -> s in the motion's time. Columns
    without a coordinate are written as 0; the pelvis translations are not written. With a
    sample-rate mapping the motion must be evenly sampled; its time then starts at its first
    sample. ``append``: add the rows to an existing table with the same columns. Written
    atomically (pitch_model.core.files): a failed write leaves the earlier file as it was."""
    path, mapping = pathlib.Path(path), _mapping(mapping)
    if set(events) != set(EVENTS):
        raise ValueError(f"events must give {list(EVENTS)}, got {sorted(events)}")
    header = [mapping.pitch_id, mapping.time or mapping.sample_rate, *mapping.events.values(), *mapping.angles]
    time = motion.time - (0.0 if mapping.time else motion.time[0])
    if mapping.time:
        clock = time
    else:
        step = np.diff(time)
        if not np.allclose(step, step.mean(), rtol=1e-12, atol=0.0):
            raise ValueError("a sample-rate table needs an evenly sampled motion (see ReferenceMotion.resampled)")
        clock = np.full(time.size, 1.0 / step.mean())
    shifted = {e: float(events[e]) - (0.0 if mapping.time else float(motion.time[0])) for e in EVENTS}
    columns = [[pitch_id] * time.size, clock, *([shifted[e]] * time.size for e in mapping.events)]
    for entry in mapping.angles.values():
        if entry is None:
            columns.append(np.zeros(time.size))
        else:
            coordinate, scale, offset = entry
            columns.append((motion.q[:, motion.index(coordinate)] / mapping.unit - offset) / scale)
    exists = append and path.is_file() and os.path.getsize(path) > 0
    if exists and _rows(path)[0] != header:
        raise ValueError(f"{path}: its columns are not those of mapping {mapping.source}; cannot append")
    text = io.StringIO()
    writer = csv.writer(text, lineterminator="\n")
    if not exists:
        writer.writerow(header)
    for k in range(time.size):
        writer.writerow([columns[0][k]] + [repr(float(c[k])) for c in columns[1:]])
    before = path.read_text(encoding="utf-8") if exists else ""
    return write_text_atomically(path, before + ("" if not before or before.endswith("\n") else "\n") + text.getvalue())
