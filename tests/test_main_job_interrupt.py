"""Ctrl-C in the middle of a solve: the main job stops IPOPT at its next iteration, exits with
130, and keeps the interrupted solve on disk marked not converged (never a complete run
directory). The signal is delivered to a worker thread, as the kernel may do with a terminal's
Ctrl-C: the main thread, waiting for the service answer, must still notice it."""
import ctypes
import json
import os
import platform
import queue
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

TGKILL = {"x86_64": 234, "aarch64": 131}.get(platform.machine())


def worker_thread(pid: int) -> int:
    """A Python worker thread of ``pid`` that does not block SIGINT."""
    for tid in sorted(int(t) for t in os.listdir(f"/proc/{pid}/task")):
        status = open(f"/proc/{pid}/task/{tid}/status").read()
        blocked = int(next(line.split()[1] for line in status.splitlines() if line.startswith("SigBlk:")), 16)
        same_name = open(f"/proc/{pid}/task/{tid}/comm").read() == open(f"/proc/{pid}/comm").read()
        if tid != pid and same_name and not blocked & (1 << (signal.SIGINT - 1)):
            return tid
    raise AssertionError("no worker thread to deliver the signal to")


@pytest.mark.skipif(TGKILL is None, reason="tgkill syscall number unknown on this architecture")
def test_ctrl_c_mid_solve_stops_the_main_job_within_seconds(tmp_path):
    env = dict(os.environ, PITCH_OUTPUT_ROOT=str(tmp_path))
    job = subprocess.Popen([sys.executable, "-m", "pitch_analysis.node.pipeline", "--case", "1", "--mesh", "10"],
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env)
    lines = queue.Queue()
    threading.Thread(target=lambda: [lines.put(line) for line in job.stdout], daemon=True).start()
    try:
        deadline = time.time() + 120
        while time.time() < deadline:
            try:
                if "iteration    25" in lines.get(timeout=1.0):   # well into step 1
                    break
            except queue.Empty:
                pass
        else:
            raise AssertionError("the solve never reported its 25th iteration")
        assert ctypes.CDLL(None, use_errno=True).syscall(TGKILL, job.pid, worker_thread(job.pid), signal.SIGINT) == 0
        start = time.time()
        job.wait(timeout=60)
        stopped_after = time.time() - start
    finally:
        if job.poll() is None:
            job.kill()
    assert job.returncode == 130
    assert stopped_after < 15.0
    runs = [d for d in tmp_path.iterdir() if d.is_dir()]
    assert len(runs) == 1 and not (runs[0] / "summary.json").exists()
    with np.load(runs[0] / "solution.npz") as saved:
        summary = json.loads(str(saved["summary"]))
    assert not summary["converged"] and summary["status"]
