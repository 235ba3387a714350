"""Rerun's usage analytics off by default: the project's recordings are athlete data.

Rerun's one opt-out for its SDK and viewer is the user's analytics config, written by
``rerun analytics disable`` (``$XDG_CONFIG_HOME/rerun/analytics.json`` on Linux; its
``FORCE_RERUN_ANALYTICS`` variable overrides it). :func:`opt_out` runs that command unless the
config already says disabled, or ``PITCH_RERUN_ANALYTICS=1`` leaves the user's choice alone.
"""
from __future__ import annotations

import json
import os
import pathlib
import subprocess
import sys

KEEP = "PITCH_RERUN_ANALYTICS"   # "1": leave Rerun's analytics setting as the user has it


def config_file() -> pathlib.Path:
    """Rerun's analytics config on Linux (the ``directories`` crate's config dir + rerun)."""
    root = os.environ.get("XDG_CONFIG_HOME") or pathlib.Path.home() / ".config"
    return pathlib.Path(root) / "rerun" / "analytics.json"


def disabled() -> bool:
    """True if the user's Rerun config has analytics off."""
    try:
        return json.loads(config_file().read_text()).get("analytics_enabled") is False
    except (OSError, ValueError, AttributeError):
        return False


def opt_out() -> None:
    """Turn Rerun's analytics off for this user, once (a no-op when already off or kept)."""
    if os.environ.get(KEEP) == "1" or disabled():
        return
    try:
        subprocess.run([sys.executable, "-m", "rerun_cli", "analytics", "disable"], check=False, timeout=60,
                       stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    except (OSError, subprocess.SubprocessError):
        pass   # no CLI: nothing else can send analytics either


if __name__ == "__main__":
    opt_out()
