#!/usr/bin/env python3
"""Fit the musculotendon geometry of the right arm's 15 muscles against MyoSuite's MyoArm
(the package tools/muscle_geometry). Run it in the reference environment, not the project's:

    .venv-reference/bin/python tools/fit_muscle_geometry.py           # writes muscle_geometry.yaml
    .venv-reference/bin/python tools/fit_muscle_geometry.py --check   # checks only, no fit
    .venv-reference/bin/python tools/fit_muscle_geometry.py --verify  # the YAML against the reference

(scripts/setup_env.sh creates .venv-reference from tools/requirements-fit.txt.)
"""
import sys

from muscle_geometry.cli import main

if __name__ == "__main__":
    sys.exit(main())
