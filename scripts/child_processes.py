"""The main job's child processes: each in its own process group, ended with the job.

A child gets SIGTERM when the job's process dies, however it dies (Linux ``PR_SET_PDEATHSIG``;
rclpy shuts a node down on SIGTERM as on SIGINT), so a killed job leaves no node running.
Its own process group keeps a terminal's Ctrl-C to the job, which stops the children in order.
"""
from __future__ import annotations

import ctypes
import os
import signal
import subprocess
import sys
import time

PR_SET_PDEATHSIG = 1   # <linux/prctl.h>
_LIBC = ctypes.CDLL(None, use_errno=True) if sys.platform.startswith("linux") else None


def _end_with(parent: int):
    """The child's set-up between fork and exec: SIGTERM on the parent's death."""
    sigterm = int(signal.SIGTERM)

    def setup() -> None:
        if _LIBC is not None:
            _LIBC.prctl(PR_SET_PDEATHSIG, sigterm, 0, 0, 0)
        if os.getppid() != parent:   # the parent died before prctl took effect
            os._exit(1)
    return setup


class Child:
    """One command run as a child process, in a process group of its own."""

    def __init__(self, name: str, argv: list[str]):
        self.name = name
        self.process = subprocess.Popen(argv, process_group=0, preexec_fn=_end_with(os.getpid()))

    @property
    def pid(self) -> int:
        return self.process.pid

    def poll(self) -> int | None:
        return self.process.poll()

    def signal(self, number: int) -> None:
        """Send ``number`` to the child's whole process group (its own children too)."""
        try:
            os.killpg(self.process.pid, number)
        except (ProcessLookupError, PermissionError):
            pass


def stop(children: list[Child], grace: float) -> None:
    """SIGINT to every child (a node stops as on Ctrl-C: the optimizer ends IPOPT at its next
    iteration and keeps the solution), SIGKILL to those still running after ``grace`` s."""
    running = [c for c in children if c.poll() is None]
    for child in running:
        child.signal(signal.SIGINT)
    deadline = time.monotonic() + grace
    while any(c.poll() is None for c in running) and time.monotonic() < deadline:
        time.sleep(0.05)
    for child in running:
        child.signal(signal.SIGKILL)   # the group: also what a child left behind
        child.process.wait()
