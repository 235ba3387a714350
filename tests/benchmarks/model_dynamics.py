"""Benchmark: inverse dynamics with the elbow reaction for a 500-sample trajectory.

Run: ./scripts/main is not needed; `source scripts/setup_env.sh && python tests/benchmarks/model_dynamics.py`.
Prints, side by side in one run (ratios matter more than absolute figures on a noisy machine):
  - bare Pinocchio rnea loop (no reaction, no reordering): the floor;
  - the core's batched inverse_dynamics with the elbow reaction in the humerus frame (target < 5 ms);
  - the same with three contact point forces;
  - the same request through the pitch_model node's ROS 2 service (target < 50 ms round trip).
"""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))   # conftest: its own ROS domain, localhost only

import numpy as np  # noqa: E402
import pinocchio as pin  # noqa: E402

from conftest import RosGraph  # noqa: E402
from pitch_interfaces.srv import InverseDynamics  # noqa: E402
from pitch_model.core.dynamics import inverse_dynamics  # noqa: E402
from pitch_model.core.model import PitcherModel  # noqa: E402
from pitch_model.node.model_node import PitchModelNode, as_float64  # noqa: E402
from timing import timed  # noqa: E402

N, REPEATS = 500, 30



def main():
    model = PitcherModel.build()
    data = model.create_data()
    rng = np.random.default_rng(0)
    q = model.lower + (model.upper - model.lower) * rng.random((N, 34))
    v, a = rng.normal(size=(N, 34)), rng.normal(size=(N, 34)) * 10
    forces = rng.normal(size=(N, 3, 3)) * 300
    qp, vp, ap = model.to_pin(q), model.to_pin(v), model.to_pin(a)
    pd = model.pin_model.createData()

    def bare():
        for i in range(N):
            pin.rnea(model.pin_model, pd, qp[i], vp[i], ap[i])

    rows = [
        ("pinocchio rnea loop (floor)", timed(bare, REPEATS)),
        ("core: ID + elbow reaction", timed(lambda: inverse_dynamics(model, data, q, v, a, reaction_joints=["elbow_r"], expressed_in="humerus_r"), REPEATS)),
        ("core: ID + elbow reaction + 3 contacts", timed(lambda: inverse_dynamics(
            model, data, q, v, a, ["lead_heel", "lead_toe", "rear_foot"], forces, ["elbow_r"], "humerus_r"), REPEATS)),
    ]
    graph = RosGraph(PitchModelNode)
    try:
        request = InverseDynamics.Request(n_samples=N, q=as_float64(q), v=as_float64(v), a=as_float64(a),
                                          reaction_joints=["elbow_r"], expressed_in="humerus_r")
        graph.call(InverseDynamics, "/pitch_model/inverse_dynamics", request)  # warm-up: discovery
        rows.append(("ROS service round trip: ID + elbow reaction",
                     timed(lambda: graph.call(InverseDynamics, "/pitch_model/inverse_dynamics", request), REPEATS)))
    finally:
        graph.close()
    floor = rows[0][1][0]
    print(f"Inverse dynamics, {N} samples, median (min) of {REPEATS} runs")
    for name, (median, best) in rows:
        print(f"  {name:<45} {median:7.2f} ms ({best:6.2f})  x{median / floor:5.2f} of the floor")


if __name__ == "__main__":
    main()
