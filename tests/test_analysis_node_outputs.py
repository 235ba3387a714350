"""The pitch_analysis node's faults and run outputs over real DDS, each test with its own graph
(one analysis node at a time on the domain)."""
import json

import pytest
import yaml

from conftest import AnalysisGraph, analysis_node
from pitch_analysis.core.recording import read_trajectory
from pitch_model.core.muscles import MuscleSet
from pitch_model.core.pitcher_identity import PitcherIdentity
from pitch_model.node.model_node import PitchModelNode
from pitch_samples import synthetic_trajectory, trajectory_message_of


@pytest.fixture(scope="module")
def muscles(pitcher):
    return MuscleSet.build(pitcher)


def test_without_a_model_node_the_result_says_so(pitcher, muscles):
    g = AnalysisGraph(analysis_node(write_outputs=False, model_prefix="/no_such_model", service_timeout=1.0))
    try:
        result = g.analyse(trajectory_message_of(synthetic_trajectory(pitcher, muscles, run_id="node-alone")))
        assert not result.valid and "/no_such_model/get_model not available" in result.message
    finally:
        g.close()


def test_outputs_make_a_complete_run_directory_and_latest_points_at_it(pitcher, muscles, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path.parent)   # a relative output_root: every output names the absolute directory
    g = AnalysisGraph(lambda context: PitchModelNode(context=context), analysis_node(output_root=tmp_path.name))
    try:
        first = g.analyse(trajectory_message_of(synthetic_trajectory(pitcher, muscles, run_id="node-out")))
        again = g.analyse(trajectory_message_of(synthetic_trajectory(pitcher, muscles, run_id="node-out")))
    finally:
        g.close()
    assert first.valid and first.output_directory == str(tmp_path / "node-out"), first.message
    assert again.output_directory == str(tmp_path / "node-out-2")  # the first run is not overwritten
    directory = tmp_path / "node-out"
    summary = json.loads((directory / "summary.json").read_text())
    assert summary["run_id"] == "node-out" and summary["solver"]["converged"] is True
    assert summary["output_directory"] == first.output_directory
    assert summary["pitcher"] == PitcherIdentity.of(pitcher).fields()
    assert summary["case"] == yaml.safe_load(synthetic_trajectory(pitcher, muscles).case_yaml) and summary["request"]["case_id"] == 1
    assert read_trajectory(directory / summary["files"]["recording"]).pitcher == PitcherIdentity.of(pitcher)
    assert summary["analysis"]["peak_ucl_load"] == pytest.approx(first.peak_ucl_load)
    assert len(summary["analysis"]["table_2"]) == 15
    files = summary["files"]
    assert (directory / files["recording"] / "metadata.yaml").is_file()
    for name in [files["mcap"], files["rerun"], files["report"], *files["figures"]]:
        assert (directory / name).is_file(), name
    assert not list(directory.rglob("*partial*"))
    assert (tmp_path / "latest").resolve() == (tmp_path / "node-out-2").resolve()


def test_an_unwritable_output_root_is_reported_and_nothing_is_presented_as_complete(pitcher, muscles, tmp_path):
    blocker = tmp_path / "not_a_directory"
    blocker.write_text("a file where the output root should be")
    g = AnalysisGraph(lambda context: PitchModelNode(context=context), analysis_node(output_root=str(blocker)))
    try:
        result = g.analyse(trajectory_message_of(synthetic_trajectory(pitcher, muscles, run_id="node-blocked")))
    finally:
        g.close()
    assert result.valid and result.output_directory == ""
    assert "outputs NOT written" in result.message


def test_a_run_id_that_is_not_a_directory_name_writes_nothing(pitcher, muscles, tmp_path):
    g = AnalysisGraph(lambda context: PitchModelNode(context=context), analysis_node(output_root=str(tmp_path / "runs")))
    try:
        result = g.analyse(trajectory_message_of(synthetic_trajectory(pitcher, muscles, run_id="../escape")))
    finally:
        g.close()
    assert result.valid and result.output_directory == "" and "is not a directory name" in result.message
    assert not (tmp_path / "escape").exists()
