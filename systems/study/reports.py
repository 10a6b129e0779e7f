"""The study's text reports: the per-action table, the comparison with the paper's
Table 1 and the noise sweep's table."""
from __future__ import annotations

import json

from esec_drake.study.metrics import summary_modes


def _pct(x):
    return "   -  " if x is None else f"{100 * x:5.1f}%"


def _num(x, fmt="5.1f"):
    if x is None:
        width = int(fmt.split(".")[0] or 5)
        return "-".rjust(max(width, 1) - 2).ljust(max(width, 1))
    return format(x, fmt)


def _cols(stats):
    p, o = stats["median_prediction_column"], stats["median_oracle_column"]
    return f"{_num(p, '4.1f')} / {_num(o, '4.1f')}"


def _late(stats) -> str:
    mean, top = stats["later_by_columns_mean"], stats["later_by_columns_max"]
    late = stats["later"] - stats["unknown"]
    text = f"{late} correct by {mean:.1f} columns on average, at most {top}" if late else \
        "no correct prediction late"
    return f"{text}; {stats['unknown']} never predicted"


# The per-action table's statistics: (heading, width, cell of a mode's stats)
_STATS = (("acc", 8, lambda s: _pct(s["accuracy"])),
          ("P", 6, lambda s: _num(s["median_P"])),
          ("col {}/oracle", 15, _cols),
          ("later", 10, lambda s: _pct(s["later_share"])))
# The summary's checks, as a line each: (key, holds for all, fails for some)
_CHECKS = (("esec_median_P_ge_sec", "ESEC median P >= SEC median P for every action",
            "ESEC median P < SEC median P (or no ESEC P) for: {}"),
           ("esec_median_P_gt_hmm", "ESEC median P > HMM median P for every action",
            "ESEC median P <= HMM median P (or no ESEC P) for: {}"))


def _heading(name: str, mode: str) -> str:
    return name.format(mode.upper()) if "{}" in name else f"{name} {mode.upper()}"


def format_table(summary: dict) -> str:
    """The per-action table: accuracy, median P, median prediction vs oracle column and
    the share of trials later than the oracle, the modes side by side."""
    modes = summary_modes(summary)
    head = f"{'action':<12} {'n':>4}" + "".join(
        "  " + " ".join(f"{_heading(name, m):>{w}}" for m in modes) for name, w, _ in _STATS)
    lines = [head, "-" * len(head)]
    rows = list(summary["per_action"].items()) + [("all", summary["overall"])]
    for name, s in rows:
        if name == "all":
            lines.append("-" * len(head))
        lines.append(f"{name:<12} {s[modes[0]]['trials']:>4}" + "".join(
            "  " + " ".join(f"{cell(s[m]):>{w}}" for m in modes) for _, w, cell in _STATS))
    o = summary["overall"]
    for m in modes:
        s = o[m]
        lines.append(f"{m.upper():>4}: {s['correct']}/{s['trials']} correct, {s['wrong']} wrong, "
                     f"{s['unknown']} unknown; later than the oracle in {s['later']} "
                     f"({_late(s)}), "
                     f"earlier in {s['earlier']}")
    for key, holds, fails in _CHECKS:
        if key in summary["checks"]:
            bad = [a for a, ok in summary["checks"][key].items() if not ok]
            lines.append(fails.format(", ".join(bad)) if bad else holds)
    return "\n".join(lines)


def table1_text(summary: dict) -> str:
    """Our median durations and prediction moments beside the paper's Table 1 (seconds;
    the paper's numbers are means, with standard deviations); empty without both
    the ESEC and the SEC trials."""
    from esec_drake.resources import reference_file
    if not {"esec", "sec"} <= set(summary_modes(summary)):
        return ""
    with open(reference_file("paper_tables.json")) as f:
        paper = json.load(f)["table1_human_demonstration"]
    per = summary["per_action"]
    lines = [f"{'Table 1':11} {'duration':>9} {'paper':>11} {'ESEC pred.':>11} {'paper':>10}"
             f" {'SEC pred.':>10} {'paper':>10}"]
    for action, row in paper.items():
        if action not in per:
            continue
        e, s = per[action]["esec"], per[action]["sec"]
        lines.append(f"{action:11} {_num(e['median_tot'], '9.1f')} {row['duration']:5.1f} ({row['duration_sd']:3.1f})"
                     f" {_num(e['median_t_pred'], '11.1f')} {row['esec_prediction']:4.1f} ({row['esec_prediction_sd']:3.1f})"
                     f" {_num(s['median_t_pred'], '10.1f')} {row['sec_prediction']:4.1f} ({row['sec_prediction_sd']:3.1f})")
    return "\n".join(lines)


def format_sweep(levels: list[dict]) -> str:
    """The noise sweep's table: accuracy, median P and the share later than the oracle
    per camera noise level, the modes side by side."""
    modes = list(levels[0]["overall"]) if levels else ["esec", "sec"]
    stats = [stat for stat in _STATS if stat[0] != "col {}/oracle"]
    head = f"{'camera noise':<22}" + "".join(
        "  " + " ".join(f"{_heading(name, m):>{w}}" for m in modes) for name, w, _ in stats)
    lines = [head, "-" * len(head)]
    for lv in levels:
        name = f"sigma {lv['sigma_mm']:g} mm" + (f" + {100 * lv['dropout']:g}% dropout"
                                                  if lv["dropout"] else "")
        lines.append(f"{name:<22}" + "".join(
            "  " + " ".join(f"{cell(lv['overall'][m]):>{w}}" for m in modes)
            for _, w, cell in stats))
    return "\n".join(lines)


def format_shifted(regimes: dict) -> str:
    """The timing-shifted evaluation: per regime ({name: summary}) and mode, accuracy,
    wrong and unknown shares, median P (correct predictions) and how often the
    prediction comes after the oracle column."""
    head = (f"{'evaluation':<22} {'mode':<5} {'correct':>8} {'wrong':>7} {'unknown':>8} "
            f"{'median P':>8} {'later':>7}")
    lines = [head, "-" * len(head)]
    for name, summary in regimes.items():
        for mode in summary_modes(summary):
            s = summary["overall"][mode]
            n = s["trials"] or 1
            lines.append(f"{name:<22} {mode.upper():<5} {_pct(s['accuracy']):>8} "
                         f"{_pct(s['wrong'] / n):>7} {_pct(s['unknown'] / n):>8} "
                         f"{_num(s['median_P']):>8} {_pct(s['later_share']):>7}")
    return "\n".join(lines)
