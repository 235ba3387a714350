"""A process killed (SIGKILL: no clean-up at all) while it writes run directories leaves no
broken file under a final name: whatever is there under a final name reads back whole."""
import json
import os
import signal
import subprocess
import sys
import textwrap
import time

from mcap.reader import make_reader

WRITER = textwrap.dedent("""
    import pathlib, sys
    sys.path.insert(0, {tests!r})
    from pitch_model.core.model import PitcherModel
    from pitch_model.core.muscles import MuscleSet
    from pitch_analysis.core.run_outputs import write_run
    from pitch_samples import synthetic_analysis
    model = PitcherModel.build()
    muscles = MuscleSet.build(model)
    tr, an = synthetic_analysis(model, muscles, n=200, run_id="killed")
    print("ready", flush=True)
    while True:
        write_run(pathlib.Path({root!r}), tr, an, model)
""")


def test_sigkill_while_writing_leaves_only_complete_files_under_final_names(tmp_path):
    root = tmp_path / "runs"
    script = WRITER.format(tests=os.path.dirname(__file__), root=str(root))
    process = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    try:
        assert process.stdout.readline().strip() == "ready"
        deadline = time.time() + 60
        while len(list(root.glob("killed*"))) < 3 and time.time() < deadline:   # mid-way through the 3rd run or later
            time.sleep(0.05)
        time.sleep(0.37)
    finally:
        process.send_signal(signal.SIGKILL)
        process.wait(timeout=10)
    complete = 0
    for directory in sorted(root.glob("killed*")):
        bag = directory / "recording"
        if bag.exists():
            with open(bag / "recording_0.mcap", "rb") as stream:
                assert sum(1 for _ in make_reader(stream, validate_crcs=True).iter_messages()) > 0
            assert (bag / "metadata.yaml").read_text().startswith("rosbag2_bagfile_information:")
        rrd = directory / "pitch.rrd"
        if rrd.exists():
            rerun = os.path.join(os.path.dirname(sys.executable), "rerun")
            assert subprocess.run([rerun, "rrd", "verify", str(rrd)], capture_output=True, timeout=120).returncode == 0
        for png in directory.glob("figures/*.png"):
            assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.read_bytes()[-8:-4] == b"IEND"
        summary = directory / "summary.json"
        if summary.exists():
            files = json.loads(summary.read_text())["files"]
            assert all((directory / f).exists() for f in [files["mcap"], files["rerun"], files["report"], *files["figures"]])
            complete += 1
    assert complete >= 2
    latest = root / "latest"
    assert (latest / "summary.json").exists()  # latest only ever points at a complete run


ONCE = textwrap.dedent("""
    import pathlib, sys, time
    sys.path.insert(0, {tests!r})
    from pitch_model.core.model import PitcherModel
    from pitch_model.core.muscles import MuscleSet
    from pitch_analysis.core.run_outputs import write_run
    from pitch_samples import synthetic_analysis
    model = PitcherModel.build()
    muscles = MuscleSet.build(model)
    tr, an = synthetic_analysis(model, muscles, n=200, run_id="twice")
    go = pathlib.Path({go!r})
    while not go.exists():
        time.sleep(0.001)
    print(write_run(pathlib.Path({root!r}), tr, an, model).directory, flush=True)
""")


def test_two_analyses_of_one_run_at_once_each_write_a_complete_directory_of_their_own(tmp_path):
    """Two analysis nodes on one domain both analyse each trajectory: neither may write into the
    other's directory (the race once broke a recording's metadata.yaml)."""
    root, go = tmp_path / "runs", tmp_path / "go"
    script = ONCE.format(tests=os.path.dirname(__file__), root=str(root), go=str(go))
    writers = [subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True) for _ in range(2)]
    time.sleep(0.5)
    go.touch()
    directories = [w.communicate(timeout=120)[0].strip() for w in writers]
    assert all(w.returncode == 0 for w in writers)
    assert sorted(directories) == [str(root / "twice"), str(root / "twice-2")]
    for directory in directories:
        files = json.loads((root / directory / "summary.json").read_text())["files"]
        with open(root / directory / files["mcap"], "rb") as stream:
            assert sum(1 for _ in make_reader(stream, validate_crcs=True).iter_messages()) > 0
