"""Stopping the main job mid-solve. Ctrl-C (SIGINT to the terminal's foreground process group):
the optimizer stops IPOPT at its next iteration, the job exits with 130 and keeps the
interrupted solve on disk marked not converged (never a complete run directory). A killed
job (SIGKILL, no clean-up of its own) leaves no node process running either."""
import json
import os
import pathlib
import queue
import signal
import subprocess
import sys
import threading
import time

import numpy as np

MAIN_JOB = pathlib.Path(__file__).resolve().parents[1] / "scripts" / "main_job.py"


def start_job(tmp_path) -> tuple[subprocess.Popen, queue.Queue]:
    """The main job in a session of its own, with Ctrl-C's default action (as a terminal runs a
    command, even where this suite runs with SIGINT ignored, as a shell's background job does),
    and its output lines."""
    env = dict(os.environ, PITCH_OUTPUT_ROOT=str(tmp_path))
    job = subprocess.Popen([sys.executable, str(MAIN_JOB), "--case", "1", "--mesh", "10"],
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env, start_new_session=True,
                           preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    lines = queue.Queue()
    threading.Thread(target=lambda: [lines.put(line) for line in job.stdout], daemon=True).start()
    return job, lines


def wait_for(lines: queue.Queue, text: str, timeout: float) -> None:
    deadline = time.time() + timeout
    while time.time() < deadline:
        try:
            if text in lines.get(timeout=1.0):
                return
        except queue.Empty:
            pass
    raise AssertionError(f"the job never printed {text!r}")


def descendants(pid: int) -> set[int]:
    """Every process below ``pid`` (by parent pid, from /proc)."""
    parents = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                stat = open(f"/proc/{entry}/stat").read()
            except OSError:
                continue
            parents[int(entry)] = int(stat.rsplit(")", 1)[1].split()[1])
    found, frontier = set(), {pid}
    while frontier:
        frontier = {child for child, parent in parents.items() if parent in frontier} - found
        found |= frontier
    return found


def alive(pids: set[int]) -> set[int]:
    """The ``pids`` still running (a zombie has ended)."""
    running = set()
    for pid in pids:
        try:
            state = open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()[0]
        except OSError:
            continue
        if state != "Z":
            running.add(pid)
    return running


def wait_until_gone(pids: set[int], timeout: float) -> dict[int, str]:
    """The ``pids`` still running after ``timeout`` s, with their command lines."""
    deadline = time.time() + timeout
    while alive(pids) and time.time() < deadline:
        time.sleep(0.2)
    left = {}
    for pid in alive(pids):
        try:
            left[pid] = open(f"/proc/{pid}/cmdline").read().replace("\0", " ").strip()
        except OSError:
            continue
    return left


def test_ctrl_c_mid_solve_stops_the_main_job_within_seconds(tmp_path):
    job, lines = start_job(tmp_path)
    try:
        wait_for(lines, "iteration    25", timeout=180)   # well into step 1
        processes = descendants(job.pid)
        assert len(processes) >= 4   # the three nodes and the solve client
        os.killpg(job.pid, signal.SIGINT)
        start = time.time()
        job.wait(timeout=60)
        stopped_after = time.time() - start
    finally:
        if job.poll() is None:
            os.killpg(job.pid, signal.SIGKILL)
    assert job.returncode == 130
    assert stopped_after < 15.0
    assert wait_until_gone(processes, timeout=5.0) == {}
    runs = [d for d in tmp_path.iterdir() if d.is_dir()]
    assert len(runs) == 1 and not (runs[0] / "summary.json").exists()
    with np.load(runs[0] / "solution.npz") as saved:
        summary = json.loads(str(saved["summary"]))
    assert not summary["converged"] and summary["solver_status"]


def test_a_killed_main_job_leaves_no_node_running(tmp_path):
    job, lines = start_job(tmp_path)
    processes = set()
    try:
        wait_for(lines, "iteration     0", timeout=180)   # the optimizer is solving
        processes = descendants(job.pid)
        assert len(processes) >= 4
        job.kill()
        job.wait(timeout=10)
        assert wait_until_gone(processes, timeout=20.0) == {}
    finally:
        job.kill()
        for pid in alive(processes):   # a failed test leaves nothing behind either
            os.kill(pid, signal.SIGKILL)
