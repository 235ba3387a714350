"""Joint trajectories in files: OpenSim ``.mot``/``.sto`` and CSV tables of coordinates over time,
read into and written from a :class:`.reference_motion.ReferenceMotion` (no ROS).

Columns are our coordinate names (pitcher.yaml, Appendix A sign conventions), OpenSim state paths
``/jointset/<joint>/<coordinate>/value`` of the exported pitcher (:func:`opensim_paths`) or
common OpenSim names mapped by :data:`DEFAULT_NAME_MAP`; angles in deg or rad as the file says,
translations in m. :func:`read_table` reads any such file's columns (also for Moco solutions,
pitch_analysis's ``opensim_solution``); :func:`load_reference` also reads measured-pitch tables
(:mod:`.measured_pitch`).
"""
from __future__ import annotations

import csv
import dataclasses
import pathlib
import warnings
from collections.abc import Mapping

import numpy as np

from pitch_model.core.opensim_export import coordinate_paths

from . import measured_pitch
from .reference_motion import TRANSLATIONS, ReferenceMotion
from .reference_notes import ReferenceWarning, clip_to_bounds, column_names


# Common OpenSim / Visual3D-export coordinate names -> (our coordinate, scale). Columns with our own
# names (pitcher.yaml) are taken as they are, in our sign conventions: a file from a model whose
# same-named coordinate has the opposite sign (e.g. gait2392's pelvis_list about +X, ours about -X,
# or Rajagopal's knee_angle_r with flexion +) needs a user mapping such as
# {"pelvis_list": ("pelvis_list", -1.0)}.
DEFAULT_NAME_MAP: dict[str, tuple[str, float]] = {}
for _side in ("r", "l"):
    DEFAULT_NAME_MAP.update({
        # Rajagopal 2016 / Holzbaur 2005 shoulder as the paper's decoupled X-Y-Z set.
        f"arm_flex_{_side}": (f"shoulder_flexion_{_side}", 1.0),
        f"arm_add_{_side}": (f"shoulder_abduction_{_side}", -1.0),   # adduction + -> abduction +
        f"arm_rot_{_side}": (f"shoulder_rotation_{_side}", 1.0),     # internal +
        # Holzbaur 2005 thoracohumeral set: plane of elevation, elevation, axial rotation.
        f"elv_angle_{_side}": (f"shoulder_flexion_{_side}", 1.0),
        f"shoulder_elv_{_side}": (f"shoulder_abduction_{_side}", 1.0),
        f"shoulder_rot_{_side}": (f"shoulder_rotation_{_side}", 1.0),
        f"shoulder_flex_{_side}": (f"shoulder_flexion_{_side}", 1.0),
        f"shoulder_add_{_side}": (f"shoulder_abduction_{_side}", -1.0),
        f"elbow_flex_{_side}": (f"elbow_flexion_{_side}", 1.0),
        f"elbow_{_side}": (f"elbow_flexion_{_side}", 1.0),
        f"pro_sup_{_side}": (f"pro_sup_{_side}", 1.0),
        f"wrist_flex_{_side}": (f"wrist_flexion_{_side}", 1.0),
        f"wrist_dev_{_side}": (f"wrist_deviation_{_side}", 1.0),     # ulnar +
        f"flexion_{_side}": (f"wrist_flexion_{_side}", 1.0),         # Holzbaur wrist
        f"deviation_{_side}": (f"wrist_deviation_{_side}", 1.0),
        f"hip_flex_{_side}": (f"hip_flexion_{_side}", 1.0),
        f"hip_add_{_side}": (f"hip_adduction_{_side}", 1.0),
        f"hip_rot_{_side}": (f"hip_rotation_{_side}", 1.0),
        f"knee_flexion_{_side}": (f"knee_angle_{_side}", -1.0),      # flexion + -> extension +
        f"knee_flex_{_side}": (f"knee_angle_{_side}", -1.0),
        f"ankle_flexion_{_side}": (f"ankle_angle_{_side}", 1.0),
    })
DEFAULT_NAME_MAP.update({
    "lumbar_bend": ("lumbar_bending", 1.0),
    "lumbar_rot": ("lumbar_rotation", 1.0),
    "lumbar_ext": ("lumbar_extension", 1.0),
    "subtalar_angle": ("subtalar_angle_r", 1.0),
})
del _side


def _parse_mapping(mapping, names) -> dict[str, tuple[str, float, float]]:
    """source column -> (coordinate, scale, offset in the file's units)."""
    table = {k: (v[0], float(v[1]), 0.0) for k, v in DEFAULT_NAME_MAP.items()}
    for source, spec in dict(mapping or {}).items():
        if isinstance(spec, str):
            entry = (spec, 1.0, 0.0)
        elif isinstance(spec, (tuple, list)) and 1 <= len(spec) <= 3 and isinstance(spec[0], str):
            entry = (spec[0], float(spec[1]) if len(spec) > 1 else 1.0, float(spec[2]) if len(spec) > 2 else 0.0)
        else:
            raise ValueError(f"mapping for {source!r} must be a coordinate name or (name, scale[, offset]); got {spec!r}")
        if entry[0] not in names:
            raise ValueError(f"mapping sends {source!r} to {entry[0]!r}, which is not a coordinate of the model")
        table[str(source)] = entry
    return table


def _numbers(cells, where, labels):
    try:
        values = [float(c) for c in cells]
    except ValueError:
        bad = next(j for j, c in enumerate(cells) if not _is_float(c))
        raise ValueError(f"{where}, column {column_names(labels, [bad])}: not a number") from None
    return values


def _is_float(text) -> bool:
    try:
        float(text)
        return True
    except ValueError:
        return False


def _read_mot(path: pathlib.Path, in_degrees):
    lines = path.read_text(encoding="utf-8", errors="replace").splitlines()
    end = next((i for i, line in enumerate(lines) if line.strip().lower() == "endheader"), None)
    if end is None:
        raise ValueError(f"{path}: no 'endheader' line; an OpenSim .mot/.sto header ends with 'endheader'")
    header = {}
    for line in lines[:end]:
        if "=" in line:
            key, _, value = line.partition("=")
            header[key.strip().lower()] = value.strip()
    degrees = header.get("indegrees")
    if degrees is not None:
        if degrees.lower() not in ("yes", "no"):
            raise ValueError(f"{path}: inDegrees is neither 'yes' nor 'no'")
        file_degrees = degrees.lower() == "yes"
        if in_degrees is not None and bool(in_degrees) != file_degrees:
            raise ValueError(f"{path}: the header says inDegrees={degrees.lower()} but in_degrees={in_degrees} was passed")
        in_degrees = file_degrees
    elif in_degrees is None:
        raise ValueError(f"{path}: the header has no inDegrees=yes|no; pass in_degrees=True or False")
    body = [(i + 1, line) for i, line in enumerate(lines[end + 1:], start=end + 1) if line.strip()]
    if not body:
        raise ValueError(f"{path}: no column labels after 'endheader'")
    labels = body[0][1].split()
    rows = []
    for number, line in body[1:]:
        cells = line.split()
        if len(cells) != len(labels):
            raise ValueError(f"{path}, line {number}: {len(cells)} values for {len(labels)} columns")
        rows.append(_numbers(cells, f"{path}, line {number}", labels))
    for key, count in (("nrows", len(rows)), ("ncolumns", len(labels))):
        if key in header:
            if not _is_float(header[key]) or int(float(header[key])) != count:
                raise ValueError(f"{path}: the header's {key} is not the file's {count}")
    return labels, rows, bool(in_degrees), header


def _read_csv(path: pathlib.Path, in_degrees):
    with open(path, newline="", encoding="utf-8", errors="replace") as stream:
        content = [(i + 1, row) for i, row in enumerate(csv.reader(stream))]
    content = [(n, [c.strip() for c in row]) for n, row in content if row and any(c.strip() for c in row)
               and not row[0].lstrip().startswith("#")]
    if not content:
        raise ValueError(f"{path}: empty CSV file")
    labels = content[0][1]
    rows = []
    for number, cells in content[1:]:
        if len(cells) != len(labels):
            raise ValueError(f"{path}, line {number}: {len(cells)} values for {len(labels)} columns")
        rows.append(_numbers(cells, f"{path}, line {number}", labels))
    return labels, rows, True if in_degrees is None else bool(in_degrees), {}


@dataclasses.dataclass(frozen=True)
class MotionTable:
    """A motion file's columns: ``labels``, ``data`` ``[n, len(labels)]`` in the file's units,
    ``time`` (s, strictly increasing), ``in_degrees`` (its angles' unit) and the ``header``'s
    ``key=value`` lines (keys lower-case; empty for CSV)."""

    path: pathlib.Path
    labels: tuple[str, ...]
    data: np.ndarray
    time: np.ndarray
    in_degrees: bool
    header: dict


def read_table(path, in_degrees: bool | None = None) -> MotionTable:
    """The columns of an OpenSim ``.mot``/``.sto`` file (header up to ``endheader`` with
    ``inDegrees=yes|no``; ``in_degrees`` for a header without it) or a CSV file (degrees unless
    ``in_degrees=False``); another suffix by its content. Checks the labels (no duplicate, a
    ``time`` column), at least 2 rows and the time axis; raises ValueError saying what and where."""
    path = pathlib.Path(path)
    if not path.is_file():
        raise ValueError(f"{path}: no such file")
    suffix = path.suffix.lower()
    if suffix in (".mot", ".sto"):
        reader = _read_mot
    elif suffix == ".csv":
        reader = _read_csv
    else:
        reader = _read_mot if "endheader" in path.read_text(encoding="utf-8", errors="replace").lower() else _read_csv
    labels, rows, degrees, header = reader(path, in_degrees)
    if len(set(labels)) != len(labels):
        dup = [j for j, x in enumerate(labels) if labels.count(x) > 1]
        raise ValueError(f"{path}: columns {column_names(labels, dup)} repeat a label")
    lower_labels = [x.lower() for x in labels]
    if "time" not in lower_labels:
        raise ValueError(f"{path}: no 'time' column among its {len(labels)} columns")
    if len(rows) < 2:
        raise ValueError(f"{path}: {len(rows)} data row(s); a motion needs at least 2")
    data = np.array(rows, dtype=float)
    time = data[:, lower_labels.index("time")]
    if not np.all(np.isfinite(time)):
        raise ValueError(f"{path}: NaN or inf in columns ['time']")
    if np.any(np.diff(time) <= 0.0):
        k = int(np.argmax(np.diff(time) <= 0.0))
        raise ValueError(f"{path}: time is not strictly increasing (data row {k + 2} after row {k + 1})")
    return MotionTable(path, tuple(labels), data, time, degrees, header)


def opensim_paths(model) -> dict[str, tuple[str, str]]:
    """OpenSim path -> ``(coordinate, kind)`` of each coordinate's ``value``, ``speed`` and
    ``accel`` in ``model``'s exported pitcher, ``/jointset/<joint>/<coordinate>/<kind>``, kind-major
    in Appendix A order; joints as pitch_model's ``opensim_export.coordinate_paths`` names them (pitcher.yaml's,
    a joint with a repeated rotation axis split into ``<joint>``, ``<joint>_2``, ...)."""
    paths = coordinate_paths(model)
    return {f"{paths[c]}/{kind}": (c, kind) for kind in ("value", "speed", "accel") for c in model.names}


def load_reference(path, model, mapping: Mapping | None = None, in_degrees: bool | None = None, pitch_id: str = "",
                   table_mapping=None, after_release: float = 0.0) -> ReferenceMotion:
    """A user's reference motion from an OpenSim ``.mot``/``.sto`` file (header up to ``endheader``
    with ``inDegrees=yes|no``, then a label row with ``time`` and coordinate columns), a CSV file
    (header row with ``time`` and coordinate names; degrees unless ``in_degrees=False``) or a
    measured-pitch table: a CSV file whose header names the pitch-id, an event or an angle column
    of ``table_mapping`` (a mapping file's path; None: the shipped one), read by :func:`.measured_pitch.read_visual3d_table` with
    ``pitch_id`` and ``after_release`` (s; other files keep all their samples; ``mapping`` and
    ``in_degrees`` do not apply to a table).

    Columns are our coordinate names (pitcher.yaml), the exported pitcher's
    ``/jointset/<joint>/<coordinate>/value`` paths (:func:`opensim_paths`; ``speed`` and ``accel``
    are not read) or names of
    :data:`DEFAULT_NAME_MAP`; ``mapping``
    adds or overrides entries: ``{column: coordinate}`` or ``{column: (coordinate, scale[, offset])}``
    (scale and offset in the file's units). Coordinates missing from the file are filled from the
    model's initial pose, unknown columns are ignored, values outside Appendix A's bounds are clipped;
    each of these is listed in the result's ``warnings`` and issued as a :class:`ReferenceWarning`.
    Malformed files raise ``ValueError`` saying what and where."""
    path = pathlib.Path(path)
    if not path.is_file():
        raise ValueError(f"{path}: no such file")
    if path.suffix.lower() not in (".mot", ".sto") and measured_pitch.is_table(path, table_mapping):
        if mapping is not None or in_degrees is not None:
            raise ValueError(f"{path}: a measured-pitch table is read by its mapping file; mapping and in_degrees do not apply")
        return measured_pitch.read_visual3d_table(path, model, pitch_id, table_mapping, after_release)
    if pitch_id:
        raise ValueError(f"{path}: pitch_id {pitch_id!r}, but this is not a measured-pitch table "
                         f"(its header names no column of {measured_pitch.load_mapping(table_mapping).source})")
    columns = read_table(path, in_degrees)
    labels, data, degrees, time = columns.labels, columns.data, columns.in_degrees, columns.time
    names = tuple(model.names)
    table = _parse_mapping(mapping, names)
    paths = opensim_paths(model)
    known = {"time", *names, *table, *paths}
    if not np.all(np.isfinite(data)):
        bad = sorted(set(np.where(~np.isfinite(data))[1]))
        raise ValueError(f"{path}: NaN or inf in columns {column_names(labels, bad, known)}")
    q = np.tile(np.asarray(model.initial_pose, dtype=float), (time.size, 1))
    filled_from, unknown = {}, []
    for j, label in enumerate(labels):
        if label.lower() == "time":
            continue
        if label in names and label not in (mapping or {}):
            target, scale, offset = label, 1.0, 0.0
        elif label in table:
            target, scale, offset = table[label]
        elif paths.get(label, ("", ""))[1] == "value":
            target, scale, offset = paths[label][0], 1.0, 0.0
        else:
            unknown.append(j)
            continue
        if target in filled_from:
            raise ValueError(f"{path}: columns {column_names(labels, [filled_from[target], j], known)} both give {target!r}")
        filled_from[target] = j
        values = scale * data[:, j] + offset
        if degrees and target not in TRANSLATIONS:
            values = np.radians(values)
        q[:, names.index(target)] = values
    notes = []
    if unknown:
        notes.append(f"ignored columns {column_names(labels, unknown)} (not coordinates of the model nor in the mapping)")
    missing = [n for n in names if n not in filled_from]
    if missing:
        notes.append(f"filled from the initial pose (not in the file): {missing}")
    q, clipped = clip_to_bounds(q, names, model.lower, model.upper)
    if clipped:
        notes.append(clipped)
    for note in notes:
        warnings.warn(f"{path.name}: {note}", ReferenceWarning, stacklevel=2)
    return ReferenceMotion(names, time, q, warnings=tuple(notes), source=str(path))


def _columns(motion: ReferenceMotion, in_degrees: bool):
    values = motion.q.copy()
    if in_degrees:
        for i, name in enumerate(motion.names):
            if name not in TRANSLATIONS:
                values[:, i] = np.degrees(values[:, i])
    return values


def write_mot(path, motion: ReferenceMotion, in_degrees: bool = True, name: str = "reference") -> pathlib.Path:
    """Write ``motion`` as an OpenSim .mot file (tab-separated, header ending with 'endheader')."""
    path = pathlib.Path(path)
    values = _columns(motion, in_degrees)
    lines = [name, "version=1", f"nRows={motion.time.size}", f"nColumns={len(motion.names) + 1}",
             f"inDegrees={'yes' if in_degrees else 'no'}", "endheader", "\t".join(("time",) + motion.names)]
    for t, row in zip(motion.time, values):
        lines.append("\t".join([repr(float(t))] + [repr(float(x)) for x in row]))
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def write_csv(path, motion: ReferenceMotion, in_degrees: bool = True) -> pathlib.Path:
    """Write ``motion`` as a CSV file (header row: time and coordinate names)."""
    path = pathlib.Path(path)
    values = _columns(motion, in_degrees)
    with open(path, "w", newline="", encoding="utf-8") as stream:
        writer = csv.writer(stream)
        writer.writerow(("time",) + motion.names)
        for t, row in zip(motion.time, values):
            writer.writerow([repr(float(t))] + [repr(float(x)) for x in row])
    return path
