"""A run's ``report.md``: the headline numbers of Section 3 and the figures (ROS-free).

The summary is summary.json's content: ``{"run_id", "pitcher": {...}, "request": {...},
"case": {...}, "solver": {"status", "converged", "iterations", "wall_time"}, "analysis":
PitchAnalysis.summary()}``. Formats:
ball speed ``41.6 m/s (93.1 mph)``; duration ``0.440 s``; UCL load ``117.0 N·m``; throw
progress ``73.0 %``; joint compression ``1698 N``; angles ``38.7°``; lead-foot air share
``50.0 %``; Table 2 in whole percent as the paper prints it (activation % of maximum,
progress %); reserve peaks ``+12.3 %`` of the joint's peak torque; the real-pitch measures in
their units (:data:`MEASURE_FORMATS`), each with its published rows (as published, and the band
in the measure's unit) and its verdict. A run that did not converge opens with a bold warning
line. For a record without ground or muscle forces (a measured pitch) the lead-foot row, Table 2
and the figures that need them say so instead. Figures are linked relative to the report, only
if they exist.
"""
from __future__ import annotations

import os
import pathlib

from pitch_model.core.files import write_text_atomically

from .analysis import MISSING_FORCE_NOTES, NO_MOTION
from .figures import FIGURES, NOT_CONVERGED
from .published_ranges import IN_BAND, KEY_MEASURES, NO_SOURCE, NOT_COMPUTED
from .settings import AnalysisSettings

MPH = 0.44704   # m/s per mile per hour (exact)
MEASURE_FORMATS = {"N m": ".1f", "%BW x BH": ".2f", "deg": ".1f", "deg/s": ".0f", "BH": ".3f", "m": ".2f",
                   "BW": ".2f", "N": ".0f"}


def _headline(a: dict) -> list[str]:
    """Rows of the headline table (quantity, value)."""
    contact = a["lead_foot_contact_progress"]
    first_contact = "never" if contact is None else f"first contact at {contact:.1f} %"
    lead_foot = (f"{a['lead_foot_air_share']:.1f} % of the motion ({first_contact})" if a["has_ground_forces"]
                 else f"not known: {MISSING_FORCE_NOTES['has_ground_forces']}")
    rows = [
        ("Ball speed at release", f"{a['ball_speed_release']:.1f} m/s ({a['ball_speed_release'] / MPH:.1f} mph)"),
        ("Motion duration", f"{a['motion_duration']:.3f} s"),
        ("Peak UCL load (Eq. 2)", f"{a['peak_ucl_load']:.1f} N·m at {a['peak_ucl_progress']:.1f} % throw progress"),
        ("Peak net elbow varus moment (inverse dynamics)", _value(a["measures"]["elbow_varus_moment"])),
        ("Peak joint compression F_JC", f"{a['peak_joint_compression']:.0f} N"),
        ("Shoulder external rotation range", f"{a['shoulder_external_rotation_range']:.1f}°"),
        ("Lead foot in the air", lead_foot),
    ]
    return ["| Quantity | Value |", "| --- | --- |", *(f"| {q} | {v} |" for q, v in rows)]


def _number(value, unit: str) -> str:
    return "NaN" if value is None else f"{value:{MEASURE_FORMATS.get(unit, '.3g')}} {unit}"


def _value(m: dict) -> str:
    """A measure's value in its unit, and in its other units in brackets."""
    also = ", ".join(_number(x, u) for u, x in m["also"].items())
    return _number(m["value"], m["unit"]) + (f" ({also})" if also and m["value"] is not None else "")


def _verdict(m: dict) -> str:
    if m["status"] == IN_BAND:
        return f"in band ({', '.join(m['sources_in_band'])})"
    if m["status"] == NOT_COMPUTED:
        return f"not computed: {m['note']}"
    return "no counted source" if m["status"] == NO_SOURCE else "**OUTSIDE** every counted band"


def _standing(band: dict) -> str:
    """A row's level, and why it does not count where that is not its level alone."""
    level = band["level"] or "level not stated"
    if band["counted"]:
        return level
    return f"{level}, context" + ("" if band["context"].startswith("level") else f": {band['context']}")


def _measures(a: dict) -> list[str]:
    """The real-pitch measures: value, each published row (as published -> its band in the
    measure's unit; context rows marked), verdict; then the count in band."""
    rows = []
    for name, m in a["measures"].items():
        published = "<br>".join(
            f"{b['source']} ({_standing(b)}): {b['published']} → {_number(b['low'], m['unit'])} to {_number(b['high'], m['unit'])}"
            for b in m["bands"]) or "none"
        rows.append(f"| {name} | {_value(m)} | {published} | {_verdict(m)} |")
    count = a["measures_in_band"]
    return ["| Measure | Value | Published (band: mean ± 2 SD, ±25 % without SD) | Verdict |", "| --- | --- | --- | --- |",
            *rows, "", f"In band: {count['in_band']} of {count['total']}; {', '.join(KEY_MEASURES)} all in band: "
            f"{'yes' if count['key_measures_in_band'] else 'no'}."]


def _table_2(a: dict) -> list[str]:
    """Table 2: peak activation (% of maximum) and the throw progress at the peak (%), or what
    the record lacks."""
    if not a["has_muscle_forces"]:
        return [f"None: {MISSING_FORCE_NOTES['has_muscle_forces']}."]
    return ["| Muscle | Peak activation (% maximum) | Throw progress at peak (%) |", "| --- | --- | --- |",
            *(f"| {r['muscle']} | {100 * r['peak_activation']:.0f} | {r['progress_at_peak']:.0f} |"
              for r in a["table_2"])]


def _reserves(a: dict) -> list[str]:
    """The reserve actuators beyond the band (% of the joint's peak torque), or a line saying none."""
    band = AnalysisSettings.load().reserve_excursion_percent
    head = f"Reserve torques beyond ±{band:.0f} % of the joint's peak torque (Appendix F):"
    if not a["has_muscle_forces"]:   # the arm's whole net moment sits in its actuators
        head = (f"Net joint moments (inverse dynamics; {MISSING_FORCE_NOTES['has_muscle_forces']}) beyond "
                f"±{band:.0f} % of the joint's peak torque:")
    if not a["reserve_excursions"]:
        return [head, "", "none."]
    return [head, "", "| Coordinate | Peak (% of peak joint torque) | Throw progress (%) |", "| --- | --- | --- |",
            *(f"| {e['coordinate']} | {e['peak_percent']:+.1f} | {e['progress']:.1f} |"
              for e in a["reserve_excursions"])]


def _figures(directory: pathlib.Path, figure_paths, a: dict) -> list[str]:
    """Image links relative to the report for the figures that exist; a note for any that do not,
    and for those the record's forces do not allow."""
    lines = []
    for _, caption, needs in FIGURES.values():
        if needs is not None and not a[needs]:
            lines += [f"_{caption}: not drawn, {MISSING_FORCE_NOTES[needs]}._", ""]
    for path in map(pathlib.Path, figure_paths):
        caption = FIGURES[path.name][1] if path.name in FIGURES else path.stem
        if path.is_file():
            lines += [f"![{caption}]({pathlib.Path(os.path.relpath(path, directory)).as_posix()})", ""]
        else:
            lines += [f"_{caption}: not written ({path.name} missing)._", ""]
    return lines


def _solver(summary: dict) -> list[str]:
    solver = summary["solver"]
    request = ", ".join(f"{k}: {v}" for k, v in summary["request"].items())
    lines = [] if solver["converged"] else [
        f"**WARNING: {NOT_CONVERGED} (solver status {solver['status']}): not a valid pitch; "
        "the numbers below describe the last iterate.**", ""]
    analysis = summary["analysis"]
    if analysis["is_motion"] is False:
        lines += [f"**WARNING: {NO_MOTION}: its last interval, played forward through the model's dynamics, "
                  f"throws the ball at {analysis['played_ball_speed']:.2f} m/s, not "
                  f"{analysis['ball_speed_release']:.2f}.**", ""]
    pitcher = summary["pitcher"]
    case = ", ".join(f"{k}: {v}" for k, v in summary["case"].items() if k != "constants")
    return lines + [f"- Request: {request}", f"- Case solved: {case}",
                    f"- Pitcher: {pitcher['height']} m, {pitcher['body_mass']} kg, data {pitcher['data_digest'][:12]}",
                    f"- Solver: {solver['status']}, converged: {'yes' if solver['converged'] else 'no'}, "
                    f"{solver['iterations']} iterations, {solver['wall_time']:.1f} s"]


def report_text(directory, summary: dict, figure_paths) -> str:
    """The Markdown of :func:`write_report`."""
    a = summary["analysis"]
    lines = [f"# Run {summary['run_id']}", "", *_solver(summary), "",
             "## Headline numbers", "", *_headline(a), "",
             "## Real-pitch measures on the published ranges (docs/analysis.md)", "", *_measures(a), "",
             f"## Peak muscle activation during arm acceleration (Table 2; from maximum external rotation at {a['arm_acceleration_start']:.0f} % to release)", "", *_table_2(a), "",
             "## Reserve actuators", "", *_reserves(a), "",
             "## Figures", "", *_figures(pathlib.Path(directory), figure_paths, a)]
    return "\n".join(lines)


def write_report(directory, summary: dict, figure_paths) -> pathlib.Path:
    """Write ``directory/report.md`` atomically; return its path."""
    text = report_text(directory, summary, figure_paths)
    return write_text_atomically(pathlib.Path(directory) / "report.md", text)
