"""OpenSim 4.6 writes files of the exported pitcher, run as its own process (like
opensim_oracle.py: OpenSim's CasADi clashes with the casadi package in one process).

stdin, JSON: "model" (pitch_model.core.opensim_export.describe's data, built here by
pitch_model.opensim_side.build), "time" (s), "arrays" ({block: {name: [...]}} for the blocks
value, speed, accel (by coordinate), control, excitation (by actuator) and activation (by muscle),
and multiplier ({label: [...]})), and "files", each {"path", "blocks": [...]} with either
- "moco": true: a MocoTrajectory of those blocks, labelled with the built model's own state and
  actuator paths, written by MocoTrajectory.write; or
- "metadata": {key: value}, "degrees": bool: a TimeSeriesTable of those blocks with that header
  (as MocoSolution.write writes its solver's status), rotational values in degrees if "degrees",
  written by STOFileAdapter.
stdout: the JSON list of the paths written.
"""
import json
import os
import sys

import numpy as np
import opensim as osim

from pitch_model.opensim_side.build import build

STATES, CONTROLS = ("value", "speed", "activation"), ("control", "excitation")


def labelled(model, arrays) -> dict:
    """OpenSim label -> (block, values, rotational) of every state, accel, control and multiplier."""
    out = {}
    names = model.getStateVariableNames()
    for path in (names.get(i) for i in range(names.getSize())):
        name, kind = path.split("/")[-2:]
        rotational = kind != "activation" and model.getCoordinateSet().get(name).getMotionType() == osim.Coordinate.Rotational
        out[path] = (kind, arrays[kind][name], rotational)
        if kind == "value":
            out[path[:-len("value")] + "accel"] = ("accel", arrays["accel"][name], rotational)
    actuators = model.getActuators()
    for actuator in (actuators.get(i) for i in range(actuators.getSize())):
        block = "excitation" if osim.Muscle.safeDownCast(actuator) is not None else "control"
        out[actuator.getAbsolutePathString()] = (block, arrays[block][actuator.getName()], False)
    out.update({label: ("multiplier", values, False) for label, values in arrays["multiplier"].items()})
    return out


def _matrix(columns, n):
    matrix = osim.Matrix(n, len(columns))
    for j, values in enumerate(columns):
        for i, value in enumerate(values):
            matrix.set(i, j, value)
    return matrix


def write(spec, columns, time):
    chosen = {label: c for label, c in columns.items() if c[0] in spec["blocks"]}
    if spec.get("moco"):
        groups = [[label for label, c in chosen.items() if c[0] in blocks]
                  for blocks in (STATES, CONTROLS, ("multiplier",), ("accel",))]
        trajectory = osim.MocoTrajectory(osim.Vector(time), *groups, [],
                                         *(_matrix([chosen[label][1] for label in labels], len(time)) for labels in groups),
                                         osim.RowVector())
        trajectory.write(spec["path"])
    else:
        table = osim.TimeSeriesTable()
        table.setColumnLabels(list(chosen))
        values = np.array([np.degrees(v) if spec["degrees"] and rotational else v for _, v, rotational in chosen.values()])
        for i, t in enumerate(time):
            table.appendRow(t, osim.RowVector(values[:, i]))
        for key, value in spec["metadata"].items():
            table.addTableMetaDataString(key, value)
        osim.STOFileAdapter.write(table, spec["path"])
    return spec["path"]


if __name__ == "__main__":
    # OpenSim logs to the process's stdout: the answer alone goes there, its log to stderr.
    answer_stream = os.fdopen(os.dup(1), "w")
    os.dup2(2, 1)
    request = json.load(sys.stdin)
    columns = labelled(build(request["model"]), request["arrays"])
    json.dump([write(spec, columns, request["time"]) for spec in request["files"]], answer_stream)
    answer_stream.close()
