"""The paper's figures (Fig. 3, Fig. 4, Appendices E and F) and the real-pitch measures figure as
PNGs, and the run's report.md."""
import re

import matplotlib.image
import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.text import Text

from pitch_analysis.core import figures
from pitch_analysis.core.figures import (
    ARM_ACCELERATION_LABEL, ARM_ACCELERATION_PERCENT, NOT_CONVERGED, plot_ground_reaction, plot_measures,
    plot_muscle_forces, plot_reserve_actuators, plot_ucl_load, ucl_load_figure, write_figures)
from pitch_analysis.core.report import MPH, write_report
from pitch_model.core.muscles import MuscleSet
from pitch_samples import synthetic_analysis

pytestmark = pytest.mark.compute

PLOTS = (plot_ucl_load, plot_muscle_forces, plot_ground_reaction, plot_reserve_actuators, plot_measures)
NAMES = {"ucl_load.png", "muscle_forces.png", "ground_reaction.png", "reserve_actuators.png", "pitch_measures.png"}


@pytest.fixture(scope="module")
def cases(pitcher):
    """Three converged synthetic cases of different durations (so different loads), one that failed."""
    muscles = MuscleSet.build(pitcher)
    out = {}
    for label, duration, converged in (("Case 1", 0.44, True), ("Case 2", 0.47, True), ("Case 3", 0.65, True),
                                       ("Case 4", 0.5, False)):
        _, a = synthetic_analysis(pitcher, muscles, run_id=label.lower().replace(" ", ""), n=200,
                                  duration=duration, converged=converged)
        out[label] = a
    return out


def converged(cases):
    return {k: a for k, a in cases.items() if a.converged}


def texts(fig) -> list[str]:
    return [t.get_text() for t in fig.findobj(Text)]


def summary_of(a, converged=True):
    return {"run_id": a.run_id, "request": {"case_id": 1, "mesh_intervals": 50},
            "case": {"case_id": 1, "target_ball_speed": 41.6, "mesh_intervals": 50, "constants": {"c_other": 0.01}},
            "pitcher": {"height": 1.905, "body_mass": 97.5, "data_digest": "ab" * 32},
            "solver": {"status": a.solver_status, "converged": converged, "iterations": 42, "wall_time": 3.04},
            "analysis": a.summary()}


def test_write_figures_writes_five_real_pngs(tmp_path, cases):
    paths = write_figures(tmp_path, cases)
    assert plt.get_fignums() == []   # Figure objects only: no pyplot figure left open
    assert {p.name for p in paths} == NAMES and all(p.parent == tmp_path / "figures" for p in paths)
    assert sorted(p.name for p in (tmp_path / "figures").iterdir()) == sorted(NAMES)   # no partial files left
    for path in paths:
        pixels = matplotlib.image.imread(path)
        assert pixels.ndim == 3 and pixels.shape[0] >= 400 and pixels.shape[1] >= 800, path.name
        assert pixels[..., :3].var() > 1e-3, f"{path.name} is blank"


def test_ucl_load_has_one_line_per_analysis_with_negative_moments_as_zero(cases):
    fig = plot_ucl_load(cases)
    legend = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert legend[:-1] == ["Case 1", "Case 2", "Case 3", f"Case 4 ({NOT_CONVERGED})"]
    assert legend[-1].startswith("signed")
    loads = {line.get_label(): line for line in fig.axes[0].get_lines() if line.get_label() in legend}
    assert len(loads) == 4
    a = cases["Case 1"]
    assert a.ucl_moment.min() < 0.0   # the sample has varus instants to hide
    np.testing.assert_array_equal(loads["Case 1"].get_ydata(), np.maximum(a.ucl_moment, 0.0))
    np.testing.assert_array_equal(loads["Case 2"].get_ydata(), cases["Case 2"].ucl_load)
    assert not np.array_equal(cases["Case 1"].ucl_load, cases["Case 2"].ucl_load)


def test_ucl_load_marks_each_peak(cases):
    fig = plot_ucl_load(cases)
    peaks = [(float(line.get_xdata()[0]), float(line.get_ydata()[0]))
             for line in fig.axes[0].get_lines() if line.get_gid() == "peak"]
    assert peaks == [(a.peak_ucl_progress, a.peak_ucl_load) for a in cases.values()]
    for a in cases.values():
        assert f"{a.peak_ucl_load:.0f} N·m at {a.peak_ucl_progress:.0f} %" in texts(fig)


@pytest.mark.parametrize("plot", PLOTS, ids=lambda p: p.__name__)
def test_not_converged_is_marked_on_every_figure(plot, cases):
    fig = plot(cases)
    assert f"{NOT_CONVERGED}: Case 4" in fig.get_suptitle()
    assert f"Case 4 ({NOT_CONVERGED})" in texts(fig)
    assert not any(NOT_CONVERGED in t for t in texts(plot(converged(cases))))


def test_muscle_forces_has_a_panel_per_muscle_and_the_paper_band(cases):
    fig = plot_muscle_forces(cases)
    panels = {ax.get_title(): ax for ax in fig.axes if ax.get_title()}
    assert set(panels) == set(cases["Case 1"].muscle_names) and len(panels) == 15
    assert ARM_ACCELERATION_PERCENT == (70.0, 90.0) and ARM_ACCELERATION_LABEL == "arm acceleration (paper: 70-90 %)"
    for muscle, ax in panels.items():
        band = [p for p in ax.patches if p.get_gid() == "arm_acceleration"]
        assert [(p.get_x(), p.get_x() + p.get_width()) for p in band] == [ARM_ACCELERATION_PERCENT]
        k = cases["Case 3"].muscle_names.index(muscle)
        assert any(np.array_equal(line.get_ydata(), cases["Case 3"].muscle_forces[:, k]) for line in ax.get_lines())
    assert ARM_ACCELERATION_LABEL in texts(fig)


def test_ground_reaction_shows_three_components_of_each_contact(cases):
    fig = plot_ground_reaction(cases)
    lines = {line.get_gid(): line for ax in fig.axes for line in ax.get_lines() if line.get_gid()}
    assert len(lines) == 4 * 3 * 3
    a = cases["Case 1"]
    for k, contact in enumerate(a.contact_names):
        for c, axis in enumerate("XYZ"):
            np.testing.assert_array_equal(lines[f"Case 1/{contact}/{axis}"].get_ydata(), a.grf_percent_bw[:, k, c])
    assert {ax.get_title() for ax in fig.axes} == set(figures.CONTACT_TITLES.values())


def test_reserve_figure_shows_the_band_and_every_excursion(cases):
    fig = plot_reserve_actuators(cases)
    panels = [ax for ax in fig.axes if ax.get_title()]
    assert [ax.get_title() for ax in panels] == list(cases["Case 1"].reserve_coordinates)
    for ax in panels:
        (band,) = [p for p in ax.patches if p.get_gid() == "reserve_band"]
        assert band.get_y() == -10.0 and band.get_height() == 20.0
    marked = sorted((ax.get_title(), float(line.get_xdata()[0]), float(line.get_ydata()[0]))
                    for ax in panels for line in ax.get_lines() if line.get_gid() == "excursion")
    expected = sorted((e.coordinate, e.progress, e.peak_percent) for a in cases.values() for e in a.reserve_excursions)
    assert expected and marked == expected


def test_report_holds_the_headline_numbers_and_links_existing_figures(tmp_path, cases):
    a = cases["Case 1"]
    paths = write_figures(tmp_path, {"Case 1": a})
    paths[2].unlink()
    text = write_report(tmp_path, summary_of(a), paths).read_text(encoding="utf-8")
    s = a.summary()
    for expected in (f"# Run {a.run_id}", "case_id: 1, mesh_intervals: 50", "42 iterations, 3.0 s",
                     "Case solved: case_id: 1, target_ball_speed: 41.6, mesh_intervals: 50\n",
                     f"Pitcher: 1.905 m, 97.5 kg, data {'ab' * 6}",
                     f"{s['ball_speed_release']:.1f} m/s ({s['ball_speed_release'] / MPH:.1f} mph)",
                     f"{s['motion_duration']:.3f} s",
                     f"{s['peak_ucl_load']:.1f} N·m at {s['peak_ucl_progress']:.1f} % throw progress",
                     f"{s['peak_joint_compression']:.0f} N", f"{s['shoulder_external_rotation_range']:.1f}°",
                     f"| Peak net elbow varus moment (inverse dynamics) | {s['measures']['elbow_varus_moment']['value']:.1f} N m",
                     f"{s['lead_foot_air_share']:.1f} % of the motion"):
        assert expected in text
    for row in s["table_2"]:
        assert f"| {row['muscle']} | {100 * row['peak_activation']:.0f} | {row['progress_at_peak']:.0f} |" in text
    assert s["reserve_excursions"]
    for e in s["reserve_excursions"]:
        assert f"| {e['coordinate']} | {e['peak_percent']:+.1f} | {e['progress']:.1f} |" in text
    links = re.findall(r"!\[[^]]*\]\(([^)]+)\)", text)
    assert links == ["figures/ucl_load.png", "figures/muscle_forces.png", "figures/reserve_actuators.png",
                     "figures/pitch_measures.png"]
    assert all((tmp_path / link).is_file() for link in links)
    assert "**WARNING" not in text


def test_report_warns_in_bold_when_not_converged(tmp_path, cases):
    a = cases["Case 4"]
    text = write_report(tmp_path, summary_of(a, converged=False), []).read_text(encoding="utf-8")
    (warning,) = [line for line in text.splitlines() if line.startswith("**WARNING")]
    assert NOT_CONVERGED in warning and a.solver_status in warning and warning.endswith("**")


def test_a_failed_figure_write_leaves_no_file_and_keeps_the_old_one(tmp_path, cases, monkeypatch):
    old = tmp_path / "ucl_load.png"
    old.write_bytes(b"earlier figure")

    def broken_savefig(fig, stream, **kwargs):
        stream.write(b"\x89PNG half")
        raise OSError("disk full")

    monkeypatch.setattr(figures.Figure, "savefig", broken_savefig)
    with pytest.raises(OSError, match="disk full"):
        ucl_load_figure(cases, old)
    with pytest.raises(OSError, match="disk full"):
        ucl_load_figure(cases, tmp_path / "new.png")
    assert old.read_bytes() == b"earlier figure"
    assert [p.name for p in tmp_path.iterdir()] == ["ucl_load.png"]


def test_unwritable_directory_leaves_no_file_under_the_final_name(tmp_path, cases):
    blocked = tmp_path / "not_a_directory"
    blocked.write_text("a file where the run directory should be")
    with pytest.raises(OSError):
        write_figures(blocked, cases)
    with pytest.raises(OSError):
        write_report(blocked, summary_of(cases["Case 1"]), [])
    assert not (blocked / "figures").exists() and not (blocked / "report.md").exists()
    assert [p.name for p in tmp_path.iterdir()] == ["not_a_directory"]


def test_a_study_puts_every_run_on_one_ucl_figure(tmp_path):
    """Two run directories (optimizer-style solution.npz + summary.json) -> one figure set."""
    import dataclasses
    import json

    from pitch_analysis.core.study import load_study, main
    from pitch_model.core.model import PitcherModel
    from pitch_model.core.muscles import MuscleSet
    from pitch_samples import synthetic_trajectory

    model = PitcherModel.build()
    muscles = MuscleSet.build(model)
    runs = []
    for case, converged in ((1, True), (3, False)):
        tr = synthetic_trajectory(model, muscles, run_id=f"run-case{case}", converged=converged)
        directory = tmp_path / tr.run_id
        directory.mkdir()
        tr.save(directory / "solution.npz")
        (directory / "summary.json").write_text(json.dumps({"request": {"case_id": case},
                                                            "analysis": {"ball_speed_release": 41.6}}))
        runs.append(str(directory))
    analyses = load_study(runs)          # each run's pitcher from its record
    assert list(analyses) == ["Case 1 at 41.6 m/s", "Case 3 at 41.6 m/s"]
    assert [a.converged for a in analyses.values()] == [True, False]
    other = tmp_path / "other-pitcher"
    other.mkdir()
    tr = synthetic_trajectory(model, muscles, run_id=other.name)
    dataclasses.replace(tr, pitcher=dataclasses.replace(tr.pitcher, data_digest="0" * 64)).save(other / "solution.npz")
    with pytest.raises(ValueError, match="not a pitcher of the installed data files"):
        load_study([*runs, str(other)])
    main([*runs, "--output", str(tmp_path / "study")])
    assert sorted(p.name for p in (tmp_path / "study" / "figures").glob("*.png")) == sorted(NAMES)
