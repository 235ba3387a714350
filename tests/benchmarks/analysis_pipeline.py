"""Benchmark: the analysis of one 200-sample pitch, piece by piece and whole.

Run: `source scripts/setup_env.sh && python tests/benchmarks/analysis_pipeline.py`.
Prints, side by side in one run (ratios matter more than absolute figures on a noisy machine):
  - the elbow series in-process (pitch_model core) and through the model node's services
    (inverse dynamics with muscle forces + forward kinematics, real DDS round trips);
  - the analysis core on top of each;
  - MCAP (rosbag2 bag), Rerun (.rrd) and figures writing;
  - the whole: service analysis + MCAP + Rerun (target < 1 s), and with figures and report.
"""
import os
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))   # conftest: its own ROS domain, localhost only

import pathlib  # noqa: E402

from conftest import RosGraph, analysis_node  # noqa: E402
from pitch_analysis.core.analysis import analyse, in_process_elbow  # noqa: E402
from pitch_analysis.core.figures import write_figures  # noqa: E402
from pitch_analysis.core.recording import write_recording  # noqa: E402
from pitch_analysis.core.rerun_recording import write_rerun  # noqa: E402
from pitch_analysis.core.run_outputs import write_run  # noqa: E402
from pitch_model.core.model import PitcherModel  # noqa: E402
from pitch_model.core.muscles import MuscleSet  # noqa: E402
from pitch_model.node.model_node import PitchModelNode  # noqa: E402
from pitch_samples import synthetic_trajectory  # noqa: E402
from timing import timed  # noqa: E402

N, REPEATS = 200, 10


def main():
    model = PitcherModel.build()
    muscles = MuscleSet.build(model)
    tr = synthetic_trajectory(model, muscles, n=N)
    peaks = dict(zip(model.names, model.peak_torques))
    graph = RosGraph(lambda context: PitchModelNode(context=context), analysis_node(write_outputs=False))
    node = graph.nodes[1]
    node._pitcher()  # GetModel once, as the node does on its first trajectory
    local = in_process_elbow(model, muscles)
    rows = {}
    try:
        rows["elbow series, in-process"] = timed(lambda: local(tr), REPEATS)
        rows["elbow series, model-node services"] = timed(lambda: node._service_elbow(tr), REPEATS)
        rows["analysis, in-process"] = timed(lambda: analyse(tr, local, peaks, model.pitcher.reserve_coordinates), REPEATS)
        analysis = analyse(tr, node._service_elbow, peaks, model.pitcher.reserve_coordinates)
        rows["analysis, model-node services"] = timed(
            lambda: analyse(tr, node._service_elbow, peaks, model.pitcher.reserve_coordinates), REPEATS)
        with tempfile.TemporaryDirectory() as tmp:
            tmp = pathlib.Path(tmp)
            counter = iter(range(10 ** 6))
            rows["MCAP (rosbag2 bag)"] = timed(
                lambda: write_recording(tmp / f"bag{next(counter)}", tr, analysis, 0), REPEATS)
            rows["Rerun (.rrd)"] = timed(lambda: write_rerun(tmp / "pitch.rrd", model, tr, analysis), REPEATS)

            def service_mcap_rerun():
                a = analyse(tr, node._service_elbow, peaks, model.pitcher.reserve_coordinates)
                k = next(counter)
                write_recording(tmp / f"bag{k}", tr, a, 0)
                write_rerun(tmp / f"pitch{k}.rrd", model, tr, a)

            rows["TOTAL: services + MCAP + Rerun (target < 1000 ms)"] = timed(service_mcap_rerun, REPEATS)
            rows["figures (4 PNG)"] = timed(lambda: write_figures(tmp, {"case": analysis}), 3)
            rows["whole run directory (write_run, with figures, report)"] = timed(
                lambda: write_run(tmp / "runs", tr, analysis, model), 3)
    finally:
        graph.close()
    print(f"Analysis of one {N}-sample pitch ({REPEATS} repeats; median / best, ms)")
    for name, (median, best) in rows.items():
        print(f"  {name:<58} {median:8.1f} {best:8.1f}")
    base = rows["elbow series, in-process"][0]
    print(f"  model-node round trip / in-process: {rows['elbow series, model-node services'][0] / base:.1f}x")


if __name__ == "__main__":
    main()
