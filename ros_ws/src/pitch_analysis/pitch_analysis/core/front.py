"""The front of a deviation-budget sweep (issue 29): per case, the peak UCL load, the elbow varus
moment and the ball speed against the budget D, with each point's measures in and out of band.

    ./scripts/main --case 1 3 --budget 2 5 10 20   (the study of those runs writes it)

Read from the runs' summary.json (the request, the resolved case's ``deviation_budgets``, the
analysis); written as ``front.md`` and ``figures/front.png`` beside the study's figures. A point
that did not converge, or is no motion of the model, is marked in the table and drawn hollow:
never a result.
"""
from __future__ import annotations

import json
import math
import pathlib

from pitch_model.core.files import write_text_atomically

from .figures import _colour, _new_figure, save_png

NONE = math.inf   # D of a run without a budget: the paper's prediction


def budget_of(case: dict) -> float:
    """deg: the run's budget (its regions' largest; inf: none)."""
    budgets = [d for d in (case.get("deviation_budgets") or {}).values() if d]
    return max(budgets) if budgets else NONE


def has_budget(directory) -> bool:
    """Whether the run in ``directory`` (its summary.json) was solved within a deviation budget."""
    summary = pathlib.Path(directory) / "summary.json"
    return summary.exists() and budget_of(json.loads(summary.read_text()).get("case", {})) != NONE


def front_rows(directories) -> list[dict]:
    """One row per run directory with a summary.json, sorted by case and budget."""
    rows = []
    for directory in map(pathlib.Path, directories):
        summary = json.loads((directory / "summary.json").read_text())
        a, case = summary["analysis"], summary.get("case", {})
        count = a["measures_in_band"]
        rows.append({"run": directory.name, "case_id": summary["request"].get("case_id"), "budget": budget_of(case),
                     "converged": a["converged"], "is_motion": a["is_motion"] is not False,
                     "peak_ucl_load": a["peak_ucl_load"], "elbow_varus_moment": a["measures"]["elbow_varus_moment"]["value"],
                     "ball_speed": a["ball_speed_release"], "in_band": f"{count['in_band']} of {count['total']}",
                     "not_in_band": list(count["not_in_band"])})
    return sorted(rows, key=lambda r: (r["case_id"], r["budget"]))


def _status(row: dict) -> str:
    if not row["converged"]:
        return "NOT CONVERGED"
    return "converged" if row["is_motion"] else "NO MOTION OF THE MODEL"


def _number(x, digits: int = 1) -> str:
    return "-" if x is None else f"{x:.{digits}f}"


def front_table(rows: list[dict]) -> str:
    """Markdown: one line per point; a coach reads which measures leave their band at which D."""
    lines = ["| case | D (deg) | status | peak UCL load (N m) | elbow varus moment (N m) | ball (m/s) | in band | outside their bands |",
             "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in rows:
        budget = "none" if r["budget"] == NONE else f"{r['budget']:g}"
        lines.append(f"| {r['case_id']} | {budget} | {_status(r)} | {_number(r['peak_ucl_load'])} | "
                     f"{_number(r['elbow_varus_moment'])} | {_number(r['ball_speed'], 2)} | {r['in_band']} | "
                     f"{', '.join(r['not_in_band']) or '-'} |")
    return "\n".join(lines) + "\n"


def plot_front(rows: list[dict]):
    """Three panels against D (a run without a budget at the right, "none"), one line per case;
    a point that is no valid pitch hollow."""
    budgets = sorted({r["budget"] for r in rows})
    x = {d: k for k, d in enumerate(budgets)}
    fig = _new_figure(11.0, 3.6)
    panels = (("peak_ucl_load", "peak UCL load (N m)"), ("elbow_varus_moment", "elbow varus moment (N m)"),
              ("ball_speed", "ball speed at release (m/s)"))
    for k, (key, title) in enumerate(panels):
        ax = fig.add_subplot(1, 3, k + 1)
        for j, case in enumerate(sorted({r["case_id"] for r in rows})):
            points = [r for r in rows if r["case_id"] == case and r[key] is not None]
            colour = _colour(j)
            ax.plot([x[r["budget"]] for r in points], [r[key] for r in points], color=colour, label=f"Case {case}")
            for r in points:
                valid = r["converged"] and r["is_motion"]
                ax.plot(x[r["budget"]], r[key], "o", color=colour, markerfacecolor=colour if valid else "white")
        ax.set_xticks(range(len(budgets)), ["none" if d == NONE else f"{d:g}" for d in budgets])
        ax.set_xlabel("deviation budget D (deg RMS per region)")
        ax.set_title(title, fontsize=9)
        ax.grid(alpha=0.3)
    fig.axes[0].legend(fontsize=8)
    fig.suptitle("The front: what a smaller change costs (hollow: not converged or no motion of the model)", fontsize=10)
    fig.tight_layout()
    return fig


def write_front(output, directories) -> list[pathlib.Path]:
    """``output/front.md`` and ``output/figures/front.png`` of the runs (each with a summary.json);
    [] if none has a budget."""
    if not any(map(has_budget, directories)):
        return []
    rows = front_rows(directories)
    output = pathlib.Path(output)
    (output / "figures").mkdir(parents=True, exist_ok=True)
    table = write_text_atomically(output / "front.md", "# The front\n\n" + front_table(rows))
    return [table, save_png(plot_front(rows), output / "figures" / "front.png")]
