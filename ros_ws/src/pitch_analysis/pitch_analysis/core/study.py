"""A study: several run directories compared on one set of figures (Fig. 3 with every case).

    python -m pitch_analysis.core.study runs/<case1> runs/<case2> runs/<case3> --output study/

Each run is re-analysed in-process from its ``solution.npz`` with the pitcher it was solved for
(its record's identity; a run whose data files differ from the installed ones is refused), and
labelled "Case <id>" from its request, or by its run id; the four figures then hold every run, a
non-converged one marked. Runs solved within deviation budgets also give the front
(core.front: front.md, figures/front.png).
"""
from __future__ import annotations

import argparse
import json
import pathlib

from pitch_model.core.model import PitcherModel
from pitch_model.core.muscles import MuscleSet
from pitch_model.core.pitcher_identity import PitcherIdentity

from .analysis import PitchAnalysis, analyse_in_process
from .figures import write_figures
from .front import NONE, budget_of, write_front
from pitch_model.core.trajectory import Trajectory


def _label(directory: pathlib.Path) -> str:
    """"Case <id> [within <D> deg] at <speed> m/s" from the run's summary.json, else the directory name."""
    summary = directory / "summary.json"
    if not summary.exists():
        return directory.name
    content = json.loads(summary.read_text())
    case = content.get("request", {}).get("case_id")
    speed = content.get("analysis", {}).get("ball_speed_release")
    budget = budget_of(content.get("case", {}))
    within = "" if budget == NONE else f" within {budget:g} deg"
    return f"Case {case}{within} at {speed:.1f} m/s" if case and speed else directory.name


def load_study(directories) -> dict[str, PitchAnalysis]:
    """label -> analysis of each run directory (its solution.npz), with the run's own pitcher."""
    out, models = {}, {}
    for directory in map(pathlib.Path, directories):
        tr = Trajectory.load(directory / "solution.npz")
        key = (tr.pitcher.height, tr.pitcher.body_mass)
        if key not in models:
            model = PitcherModel.build(*key)
            models[key] = (model, MuscleSet.build(model), PitcherIdentity.of(model))
        model, muscles, identity = models[key]
        if not identity.same_as(tr.pitcher):
            raise ValueError(f"{directory}: solved for {tr.pitcher}, not a pitcher of the installed data files")
        label = _label(directory)
        out[label if label not in out else f"{label} ({directory.name})"] = analyse_in_process(tr, model, muscles)
    return out


def main(args=None):
    parser = argparse.ArgumentParser(prog="study", description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", help="run directories (each with solution.npz)")
    parser.add_argument("--output", default="study", help="directory for figures/ (default: study)")
    options = parser.parse_args(args)
    analyses = load_study(options.runs)
    for label, a in analyses.items():
        mark = "" if a.converged else "  NOT CONVERGED"
        print(f"{label}: peak UCL load {a.peak_ucl_load:.1f} N m at {a.peak_ucl_progress:.0f} %, "
              f"ball {a.ball_speed_release:.2f} m/s{mark}")
    for path in write_figures(pathlib.Path(options.output), analyses):
        print(path)
    for path in write_front(options.output, [d for d in options.runs if (pathlib.Path(d) / "summary.json").exists()]):
        print(path)   # runs solved within deviation budgets: their front


if __name__ == "__main__":
    main()
