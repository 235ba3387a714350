"""Solve requests: the paper's cases and custom ones, resolved and checked before any solve.

``resolve(request)`` turns the fields of a SolveCase request (case id and optional overrides)
into a :class:`CaseSpec`, or raises :class:`RequestError` with a message that says what is
wrong. Case constants come from ``data/cases.yaml`` (Eq. (1), Eq. (3), Section 2.4).
"""
from __future__ import annotations

import dataclasses
import math
import pathlib

import yaml

from pitch_model.core.share import package_data_file

MESH_LIMITS = (5, 1000)


class RequestError(ValueError):
    """A request that cannot be solved as asked; nothing was started."""


@dataclasses.dataclass(frozen=True)
class CaseSpec:
    case_id: int
    name: str
    formulation: str               # a declaration of cases.yaml's formulations (core.problem)
    target_ball_speed: float       # m/s
    w1_ball_speed: float
    w2_foot_speed: float
    w3_valgus: float
    c_shoulder_rotation: float
    c_other: float
    support_fraction: float        # last share of the motion in which the feet carry support_load_bw (0: none)
    deviation_budgets: dict        # body region (cases.yaml) -> deg RMS from the reference in step 2 (0: none, D = inf)
    mesh_intervals: int
    max_iterations: int
    max_wall_time: float           # s
    constants: dict                # the rest of cases.yaml's defaults

    def values(self) -> dict:
        """The case's values by name, as a formulation's entries name them (core.problem)."""
        fields = {f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.name not in ("constants", "deviation_budgets")}
        budgets = {f"deviation_budget_{region}": d for region, d in self.deviation_budgets.items()}
        return {**self.constants, **fields, **budgets}


def data_file() -> pathlib.Path:
    """The installed cases.yaml, or the source tree's."""
    return package_data_file("pitch_optimizer", "cases.yaml", __file__)


def load_cases(path=None) -> dict:
    with open(path or data_file(), encoding="utf-8") as stream:
        return yaml.safe_load(stream)


def _override(name: str, value, default):
    """A request field: 0 (the message default) keeps ``default``; NaN, inf or negative is an error."""
    if value is None:
        return default
    value = float(value)
    if not math.isfinite(value):
        raise RequestError(f"{name} must be a finite number, got {value}")
    if value < 0:
        raise RequestError(f"{name} must not be negative, got {value}")
    return value if value > 0 else default


def resolve(case_id: int, overrides: dict, defaults: dict, cases: dict | None = None) -> CaseSpec:
    """The case to solve. ``overrides``: the SolveCase request's optional fields by name;
    ``defaults``: mesh_intervals, max_iterations, max_wall_time (the node's parameters)."""
    cases = cases or load_cases()
    table, constants = cases["cases"], dict(cases["defaults"])
    if case_id not in (0, *table):
        raise RequestError(f"case_id must be 0 (custom) or one of {sorted(table)}, got {case_id}")
    base = {**constants, **(table.get(case_id) or {})}
    speed = _override("target_ball_speed", overrides.get("target_ball_speed"), base.get("target_ball_speed"))
    if speed is None:
        raise RequestError("case_id 0 (custom) needs target_ball_speed > 0 (m/s)")
    weights = {k: _override(k, overrides.get(k), base[k])
               for k in ("w1_ball_speed", "w2_foot_speed", "w3_valgus", "c_shoulder_rotation")}
    support = _override("support_fraction", overrides.get("support_fraction"), float(base["support_fraction"]))
    if support > 1:
        raise RequestError(f"support_fraction is a share of the motion, at most 1, got {support}")
    budget = _override("deviation_budget", overrides.get("deviation_budget"), float(base["deviation_budget"]))
    budgets = {r: _override(f"deviation_budget_{r}", overrides.get(f"deviation_budget_{r}"), budget) for r in cases["body_regions"]}
    mesh = int(overrides.get("mesh_intervals") or defaults["mesh_intervals"])
    if not MESH_LIMITS[0] <= mesh <= MESH_LIMITS[1]:
        raise RequestError(f"mesh_intervals must be in [{MESH_LIMITS[0]}, {MESH_LIMITS[1]}], got {mesh}")
    formulation = str(overrides.get("formulation") or base["formulation"])
    two_steps = sorted(n for n, f in cases["formulations"].items() if set(f) == {"tracking", "predictive"})
    if formulation not in two_steps:
        raise RequestError(f"formulation must be one of {two_steps} (a case solves both steps), got {formulation!r}")
    wall = _override("max_wall_time", overrides.get("max_wall_time"), float(defaults["max_wall_time"]))
    return CaseSpec(
        case_id=case_id,
        name=base.get("name", "custom"),
        formulation=formulation,
        target_ball_speed=speed,
        mesh_intervals=mesh,
        max_iterations=int(overrides.get("max_iterations") or defaults["max_iterations"]),
        max_wall_time=wall,
        c_other=float(constants["c_other"]),
        support_fraction=support,
        deviation_budgets=budgets,
        constants=constants,
        **weights,
    )
