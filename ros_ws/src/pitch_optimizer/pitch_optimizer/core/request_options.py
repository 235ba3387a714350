"""The command-line options of a solve request, shared by the ``solve`` client and the main job.

Each request option is one field of the SolveCase request (pitch_interfaces/srv/SolveCase.srv;
0 or "" keeps the case's value); the pitcher options choose or check the model node's pitcher.
"""
from __future__ import annotations

import argparse

from .deviation import body_regions

BODY_REGIONS = tuple(body_regions())

OPTIONS = {  # option -> SolveCase request field (0 or "" = the case's default)
    "speed": "target_ball_speed", "w1": "w1_ball_speed", "w2": "w2_foot_speed", "w3": "w3_valgus",
    "c_shoulder": "c_shoulder_rotation", "support": "support_fraction", "mesh": "mesh_intervals", "max_iterations": "max_iterations",
    "max_wall_time": "max_wall_time", "formulation": "formulation", "pitch_id": "pitch_id",
    "budget": "deviation_budget", **{f"budget_{r}": f"deviation_budget_{r}" for r in BODY_REGIONS},
}


def add_request_arguments(parser: argparse.ArgumentParser, several_cases: bool = False) -> None:
    """The SolveCase fields as options; ``several_cases``: --case takes a list (solved in turn)."""
    if several_cases:
        parser.add_argument("--case", type=int, nargs="+", default=[1], help="cases to solve in turn: 1, 2, 3 (the paper's) or 0 (custom, needs --speed)")
    else:
        parser.add_argument("--case", type=int, default=1, help="1, 2, 3 (the paper's cases) or 0 (custom, needs --speed)")
    parser.add_argument("--speed", type=float, default=0.0, help="target ball speed, m/s")
    for name in ("w1", "w2", "w3", "c_shoulder"):
        parser.add_argument(f"--{name.replace('_', '-')}", dest=name, type=float, default=0.0, help=f"cost weight {OPTIONS[name]}")
    budget = "deviation budget, deg RMS from the reference in each body region (0: none, the paper's prediction)"
    if several_cases:
        parser.add_argument("--budget", type=float, nargs="+", default=[0.0], help=budget + "; several: each case at each (the front)")
    else:
        parser.add_argument("--budget", type=float, default=0.0, help=budget)
    for region in BODY_REGIONS:
        parser.add_argument(f"--budget-{region.replace('_', '-')}", dest=f"budget_{region}", type=float, default=0.0,
                            help=f"the {region.replace('_', ' ')}'s own budget, deg (0: --budget)")
    parser.add_argument("--support", type=float, default=0.0,
                        help="beyond the paper: the feet carry >= 1 body weight over this last share of the motion (0.2: the last fifth)")
    parser.add_argument("--mesh", type=int, default=0, help="mesh intervals")
    parser.add_argument("--max-iterations", type=int, default=0, help="IPOPT iterations per step")
    parser.add_argument("--max-wall-time", type=float, default=0.0, help="s, both steps")
    parser.add_argument("--formulation", default="", help="a formulation of cases.yaml (e.g. paper); default: the case's")
    parser.add_argument("--pitch-id", default="", help="the pitch of a measured-pitch table to track (default: the optimizer's pitch_id parameter, else the table's only pitch)")


def add_pitcher_arguments(parser: argparse.ArgumentParser, verb: str) -> None:
    """--height, --mass and --reference; ``verb`` says what the pitcher options do here."""
    parser.add_argument("--height", type=float, default=None, help=f"{verb} the pitcher's height, m")
    parser.add_argument("--mass", type=float, default=None, help=f"{verb} the pitcher's body mass (without the ball), kg")
    parser.add_argument("--reference", default="",
                        help="tracking reference of step 1: a .mot or .csv file or a measured-pitch table "
                             "(default: the optimizer's reference_file parameter)")


def request_argv(options: argparse.Namespace, case: int, budget: float) -> list[str]:
    """The request options of ``options`` for one ``case`` at one deviation ``budget``, as
    command-line arguments."""
    argv = ["--case", str(case)]
    for name in OPTIONS:
        argv += [f"--{name.replace('_', '-')}", str(budget if name == "budget" else getattr(options, name))]
    return argv
