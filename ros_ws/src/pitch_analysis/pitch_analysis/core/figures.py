"""The paper's figures for one or several analysed pitches, as PNG files (ROS-free).

Each ``plot_*`` builds a matplotlib :class:`~matplotlib.figure.Figure` on its own Agg canvas
(no pyplot: nothing registered globally, nothing to close) from labelled analyses, e.g. ``{"Case 1": a1, "Case 2": a2}``; each ``*_figure`` writes
that figure to a PNG atomically. The horizontal axis is throw progress (%): 0 at the start of
the motion (the paper's "initiation of arm-cocking"), 100 at ball release [attias, Figs. 3, 4,
E3, F5]. An analysis whose solve did not converge is labelled "NOT CONVERGED" in the legend and
named in the figure's title.

- Fig. 3: UCL load max(M_UCL, 0) (N m), negative moments drawn as zero load; signed M_UCL dashed.
- Fig. 4: the 15 muscles' tendon forces (N), arm acceleration band shaded.
- Appendix E: ground reaction forces of lead heel, lead toe and rear foot (% body weight).
- Appendix F: reserve torques (% of the joint's peak torque) with the excursion band.
"""
from __future__ import annotations

import os
import pathlib
from typing import Mapping

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.ticker import MaxNLocator

from pitch_model.core.files import write_atomically

from .analysis import AnalysisSettings, PitchAnalysis

# [attias, Section 3.3 and Fig. 4 caption: "70% to 90% represents the arm acceleration phase"]:
# the paper's reading of its own figures, shaded as it is there, not a phase detected here.
ARM_ACCELERATION_PERCENT = (70.0, 90.0)
ARM_ACCELERATION_LABEL = "arm acceleration (paper: {:.0f}-{:.0f} %)".format(*ARM_ACCELERATION_PERCENT)
NOT_CONVERGED = "NOT CONVERGED"
PROGRESS_LABEL = "throw progress (%)"
PANEL_PROGRESS_TICKS = (0, 25, 50, 75, 100)
DPI = 110
# Fig. 4 caption's order: triceps, anconeus, biceps, brachialis, flexor-pronators, FDS.
FIG4_MUSCLES = ("TRIlong", "TRIlat", "TRImed", "ANC", "BIClong", "BICshort", "BRA",
                "FCR", "FCU", "PL", "PT", "FDSL", "FDSR", "FDSM", "FDSI")
CONTACT_TITLES = {"lead_heel": "lead-foot heel sphere", "lead_toe": "lead-foot toe sphere",
                  "rear_foot": "rear foot (point constraint)"}
GRF_COMPONENTS = ("X anterior (toward home plate)", "Y lateral (glove side)", "Z vertical")
GRF_COLOURS = ("tab:blue", "tab:orange", "tab:green")
LINE_STYLES = ("-", "--", ":", "-.")

Analyses = Mapping[str, PitchAnalysis]


def _new_figure(width: float, height: float) -> Figure:
    """A figure on its own Agg canvas (inches)."""
    fig = Figure(figsize=(width, height), dpi=DPI)
    FigureCanvasAgg(fig)
    return fig


def _label(label: str, analysis: PitchAnalysis) -> str:
    return label if analysis.converged else f"{label} ({NOT_CONVERGED})"


def _title(fig: Figure, text: str, analyses: Analyses) -> None:
    """Figure title; a second, red line names the analyses that did not converge."""
    failed = [label for label, a in analyses.items() if not a.converged]
    if failed:
        fig.suptitle(f"{text}\n{NOT_CONVERGED}: {', '.join(failed)}", color="tab:red", fontsize=11)
    else:
        fig.suptitle(text, fontsize=11)


def _colour(k: int) -> str:
    return f"C{k % 10}"


def plot_ucl_load(analyses: Analyses) -> Figure:
    """Fig. 3: UCL load (N m) of every analysis on one axes, each peak marked; the signed
    moment M_UCL = T - M_Art dashed (negative: varus, the ligament unloaded)."""
    fig = _new_figure(9.5, 4.6)
    ax = fig.add_axes((0.08, 0.27, 0.88, 0.6))   # the legend below: run ids are long
    for k, (label, a) in enumerate(analyses.items()):
        ax.plot(a.throw_progress, a.ucl_load, color=_colour(k), lw=1.8, label=_label(label, a))
        ax.plot(a.throw_progress, a.ucl_moment, color=_colour(k), lw=0.9, ls="--", label="_signed")
        ax.plot(a.peak_ucl_progress, a.peak_ucl_load, "o", color=_colour(k), gid="peak", clip_on=False)
        ax.annotate(f"{a.peak_ucl_load:.0f} N·m at {a.peak_ucl_progress:.0f} %",
                    (a.peak_ucl_progress, a.peak_ucl_load), xytext=(-6, 6), textcoords="offset points",
                    ha="right", fontsize=8, color=_colour(k))
    ax.axhline(0.0, color="0.5", lw=0.6)
    ax.margins(y=0.12)
    signed = Line2D([], [], color="0.3", lw=0.9, ls="--", label="signed $M_{UCL}$ (< 0: zero load)")
    ax.legend(handles=[*ax.get_legend_handles_labels()[0], signed], fontsize=8, loc="upper center",
              bbox_to_anchor=(0.5, -0.14), ncol=2)
    ax.set(xlim=(0, 100), xlabel=PROGRESS_LABEL, ylabel="UCL load (N·m)")
    _title(fig, "UCL load, Eq. (2): max(T − $M_{Art}$, 0) (after Attias et al., Fig. 3)", analyses)
    return fig


def _panel(ax, title: str) -> None:
    """A small panel of a grid: title at a fixed height (no automatic placement, which costs a
    layout pass per axes), few ticks."""
    ax.set_title(title, fontsize=9, pad=3, y=1.0)
    ax.set_xlim(0, 100)
    ax.set_xticks(PANEL_PROGRESS_TICKS)
    ax.yaxis.set_major_locator(MaxNLocator(4))
    ax.tick_params(labelsize=7)


def _muscle_columns(analysis: PitchAnalysis) -> dict:
    return {name: k for k, name in enumerate(analysis.muscle_names)}


def plot_muscle_forces(analyses: Analyses) -> Figure:
    """Fig. 4: tendon force (N) of each of the 15 muscles, one panel each, the paper's arm
    acceleration band shaded."""
    fig = _new_figure(11.0, 11.0)
    axes = fig.subplots(5, 3, sharex=True).ravel()
    fig.subplots_adjust(left=0.07, right=0.98, bottom=0.06, top=0.88, hspace=0.35, wspace=0.25)
    columns = {label: _muscle_columns(a) for label, a in analyses.items()}
    for ax, muscle in zip(axes, FIG4_MUSCLES):
        ax.axvspan(*ARM_ACCELERATION_PERCENT, color="0.88", label=ARM_ACCELERATION_LABEL, gid="arm_acceleration")
        for k, (label, a) in enumerate(analyses.items()):
            ax.plot(a.throw_progress, a.muscle_forces[:, columns[label][muscle]], color=_colour(k), lw=1.3,
                    label=_label(label, a))
        _panel(ax, muscle)
    for ax in axes[::3]:
        ax.set_ylabel("force (N)", fontsize=8)
    for ax in axes[-3:]:
        ax.set_xlabel(PROGRESS_LABEL, fontsize=8)
    fig.legend(*axes[0].get_legend_handles_labels(), loc="upper center", ncol=4, fontsize=8,
               bbox_to_anchor=(0.5, 0.95))
    _title(fig, "Muscle forces of the throwing arm (after Attias et al., Fig. 4)", analyses)
    return fig


def plot_ground_reaction(analyses: Analyses) -> Figure:
    """Appendix E: X, Y, Z ground reaction of the lead heel, lead toe and rear foot (% body
    weight, world axes); components by colour, analyses by line style."""
    fig = _new_figure(13.0, 4.6)
    axes = fig.subplots(1, len(CONTACT_TITLES), sharey=True)
    fig.subplots_adjust(left=0.06, right=0.99, bottom=0.13, top=0.74, wspace=0.08)
    for ax, (contact, title) in zip(axes, CONTACT_TITLES.items()):
        for k, (label, a) in enumerate(analyses.items()):
            grf = a.grf_percent_bw[:, a.contact_names.index(contact)]
            for c, colour in enumerate(GRF_COLOURS):
                ax.plot(a.throw_progress, grf[:, c], color=colour, ls=LINE_STYLES[k % len(LINE_STYLES)], lw=1.3,
                        gid=f"{label}/{contact}/{'XYZ'[c]}")
        ax.axhline(0.0, color="0.5", lw=0.6)
        ax.set_title(title, y=1.0)
        ax.set(xlim=(0, 100), xlabel=PROGRESS_LABEL)
    axes[0].set_ylabel("ground reaction force (% BW)")
    components = [Line2D([], [], color=colour, label=name) for name, colour in zip(GRF_COMPONENTS, GRF_COLOURS)]
    cases = [Line2D([], [], color="0.2", ls=LINE_STYLES[k % len(LINE_STYLES)], label=_label(label, a))
             for k, (label, a) in enumerate(analyses.items())]
    fig.legend(handles=components + cases, loc="upper center", ncol=len(components) + len(cases), fontsize=8,
               bbox_to_anchor=(0.5, 0.88))
    _title(fig, "Ground reaction forces, % body weight (after Attias et al., Appendix E)", analyses)
    return fig


def plot_reserve_actuators(analyses: Analyses, band_percent: float | None = None) -> Figure:
    """Appendix F: reserve torque of the 7 throwing-arm coordinates (% of the joint's peak
    torque over the motion), the ±band shaded (default: analysis.yaml's excursion threshold,
    10 %) and each analysis's excursions beyond it marked with their peak value."""
    band = AnalysisSettings.load().reserve_excursion_percent if band_percent is None else band_percent
    coordinates = next(iter(analyses.values())).reserve_coordinates
    fig = _new_figure(13.0, 6.4)
    axes = fig.subplots(2, 4, sharex=True).ravel()
    fig.subplots_adjust(left=0.06, right=0.99, bottom=0.09, top=0.86, hspace=0.3, wspace=0.28)
    for ax, coordinate in zip(axes, coordinates):
        ax.axhspan(-band, band, color="0.9", label=f"±{band:.0f} % of peak joint torque", gid="reserve_band")
        for k, (label, a) in enumerate(analyses.items()):
            j = a.reserve_coordinates.index(coordinate)
            ax.plot(a.throw_progress, a.reserve_percent[:, j], color=_colour(k), lw=1.3, label=_label(label, a))
            for e in (e for e in a.reserve_excursions if e.coordinate == coordinate):
                ax.plot(e.progress, e.peak_percent, "v" if e.peak_percent < 0 else "^", color=_colour(k),
                        gid="excursion", clip_on=False)
                ax.annotate(f"{e.peak_percent:+.0f} %", (e.progress, e.peak_percent), xytext=(-4, 0),
                            textcoords="offset points", ha="right", va="center", fontsize=7, color=_colour(k))
        _panel(ax, coordinate)
    for ax in axes[4:]:
        ax.set_xlabel(PROGRESS_LABEL, fontsize=8)
    for ax in axes[::4]:
        ax.set_ylabel("reserve torque (% peak)", fontsize=8)
    axes[-1].axis("off")
    axes[-1].legend(*axes[0].get_legend_handles_labels(), loc="center", fontsize=8)
    _title(fig, "Reserve actuators, % of peak joint torque (after Attias et al., Appendix F)", analyses)
    return fig


def save_png(fig: Figure, path: str | os.PathLike) -> pathlib.Path:
    """Write ``fig`` to ``path`` as PNG (DPI dots per inch), atomically. zlib level 1: about
    0.1 s less for the four figures than the default 6, for files some 10 % larger."""
    return write_atomically(path, lambda stream: fig.savefig(stream, format="png", dpi=DPI,
                                                             pil_kwargs={"compress_level": 1}))


def ucl_load_figure(analyses: Analyses, path) -> pathlib.Path:
    """Fig. 3 as a PNG at ``path``."""
    return save_png(plot_ucl_load(analyses), path)


def muscle_forces_figure(analyses: Analyses, path) -> pathlib.Path:
    """Fig. 4 as a PNG at ``path``."""
    return save_png(plot_muscle_forces(analyses), path)


def ground_reaction_figure(analyses: Analyses, path) -> pathlib.Path:
    """Appendix E as a PNG at ``path``."""
    return save_png(plot_ground_reaction(analyses), path)


def reserve_figure(analyses: Analyses, path) -> pathlib.Path:
    """Appendix F as a PNG at ``path``."""
    return save_png(plot_reserve_actuators(analyses), path)


# File name -> (writer, caption); the report embeds the figures under these captions.
FIGURES = {
    "ucl_load.png": (ucl_load_figure, "UCL load over throw progress (after Attias et al., Fig. 3)"),
    "muscle_forces.png": (muscle_forces_figure, "Muscle forces (after Attias et al., Fig. 4)"),
    "ground_reaction.png": (ground_reaction_figure, "Ground reaction forces (after Attias et al., Appendix E)"),
    "reserve_actuators.png": (reserve_figure, "Reserve actuators (after Attias et al., Appendix F)"),
}


def write_figures(directory, analyses: Analyses) -> list[pathlib.Path]:
    """Write the four figures into ``directory/figures/`` (created); return their paths."""
    target = pathlib.Path(directory) / "figures"
    target.mkdir(parents=True, exist_ok=True)
    return [write(analyses, target / name) for name, (write, _) in FIGURES.items()]
