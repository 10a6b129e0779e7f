"""The main job: two robots chain five actions on each other's predictions (Table 2).

    esec demo [--out DIR] [--sequence sequence1]
              [--modes none,sec,esec] [--no-hide]

First, briefly, the block-world Hide watched by the camera: its ESEC in the layout of the
paper's Figure 1, compared with the figure, and when the committed libraries predict it
(DIR/hide_esec.json, DIR/hide.html, DIR/hide_diagram.svg). Then the robots' game
(diagrams/robot_game.py) plays sequence 1 in the three modes -- no prediction, SEC, ESEC
-- and prints a Table-2 style table: our robots' completion times and P beside the
paper's robot and human columns. Each mode writes DIR/game/sequence<N>_<mode>.json and
DIR/game/sequence<N>_<mode>/ (game.html, diagram.svg, timeline.png). Default DIR: out/.
"""
from __future__ import annotations

import argparse
import json
import os
import sys

from esec_drake.cli.main import prog as command_prog
from esec_drake.diagrams.block_world import simulate_scene
from esec_drake.event_chain.esec_table import format_esec
from esec_drake.output_files import OutputError, check_output_path, write_json
from esec_drake.resources import reference_file, sequence_file

REFERENCE = reference_file("figure1_hide_esec.json")


def compare_with_figure1(esec, reference_path: str = REFERENCE) -> str:
    """One paragraph: does the T/N sub-table match Figure 1, which SSR/DSR cells differ."""
    if not os.path.exists(reference_path):
        return f"(Figure 1 reference not found at {reference_path})"
    with open(reference_path) as f:
        ref = json.load(f)["columns"]
    lines = []
    tn_ok = len(ref) == len(esec.columns) and all(
        tuple(r["tn"]) == c.tn for r, c in zip(ref, esec.columns))
    lines.append(f"Figure 1: {len(ref)} columns, ours {len(esec.columns)}; "
                 f"T/N sub-table {'identical' if tn_ok else 'DIFFERENT'}.")
    if len(ref) != len(esec.columns):
        # cell by cell only where the columns pair up (the camera sees the block go a
        # few frames before the cover lands: one T/N column more than the figure's)
        lines.append("  (the columns do not pair up; tests/block_world/test_hide_scene.py "
                     "states the differences and their reasons)")
        return "\n".join(lines)
    for k, (r, c) in enumerate(zip(ref, esec.columns)):
        for sub in ("ssr", "dsr"):
            for pair, want, got in zip(esec.pairs, r[sub], getattr(c, sub)):
                if want != got:
                    lines.append(f"  C{k} {sub.upper()} {pair}: figure {want}, ours {got}")
    return "\n".join(lines)


def table2(results: dict, sequence: int, paper: dict) -> str:
    """Our none / SEC / ESEC completion times and P (against our none-mode time, as the
    paper's robot P is against its robot total without prediction) beside the paper's."""
    row = next(r for r in paper["table2_sequences"]["rows"] if r["sequence"] == sequence)
    robot_none = paper["table2_sequences"]["robot_total_without_prediction"][str(sequence)]
    none = results.get("none", {}).get("completion_time")
    lines = [f"Table 2, sequence {sequence} ({', '.join(row['actions'])}); seconds, P in brackets",
             f"{'':10}{'ours (robots)':>16}{'paper robots':>16}{'paper humans':>16}"]
    for mode, robot, human in (("none", (robot_none, None), (paper['table2_sequences']['human_total_without_prediction']['mean'], None)),
                               ("sec", (row["robot_sec"], row["robot_sec_P"]), (row["human_sec"], row["human_sec_P"])),
                               ("esec", (row["robot_esec"], row["robot_esec_P"]), (row["human_esec"], row["human_esec_P"]))):
        r = results.get(mode)
        if r is None:
            ours = "-"
        elif r.get("completion_time") is None:
            ours = "failed"
        else:
            P = (1.0 - r["completion_time"] / none) * 100.0 if none and mode != "none" else None
            ours = f"{r['completion_time']:.1f}" + (f" ({P:.1f})" if P is not None else "")
        cell = lambda v: f"{v[0]:.1f}" + (f" ({v[1]:.1f})" if v[1] is not None else "")
        lines.append(f"{mode:10}{ours:>16}{cell(robot):>16}{cell(human):>16}")
    return "\n".join(lines)


def play_game(args) -> int:
    from esec_drake.cli.run import run as run_game
    from esec_drake.diagrams.robot_game import load_sequence
    args.sequence = sequence_file(args.sequence)
    sequence = load_sequence(args.sequence)
    folder = os.path.join(args.out, "game")
    results, failed = {}, False
    for mode in args.modes.split(","):
        def progress(t, report, mode=mode):
            done = sum(1 for e in report.state.end if e is not None)
            print(f"\rsequence {sequence.sequence}, {mode}: t = {t:5.1f} s, actions done {done}/5",
                  end="", file=sys.stderr, flush=True)
        stem = os.path.join(folder, f"sequence{sequence.sequence}_{mode}")
        result = run_game(args.sequence, mode, record=stem, json_path=stem + ".json",
                          progress=progress)
        print(file=sys.stderr)
        results[mode] = result
        acts = ", ".join(f"{a['name']}" + (f" (predicted {a['predicted']} at {a['predicted_at']:.1f} s)"
                                            if a["predicted"] else "") for a in result["actions"])
        print(f"{mode:5}: {acts}")
        for e in result["recognition_errors"]:
            print(f"       recognition error: {e}")
        if result["failure"] or not result["finished"]:
            failed = True
            print(f"       FAILED: {result['failure']}")
        completion = result["completion_time"]
        print(f"       completion {'-' if completion is None else f'{completion:.1f}'} s, "
              f"real-time factor {result['rtf']:.2f}; "
              f"wrote {stem}.json and {stem}/ (game.html, diagram.svg, timeline.png)")
    with open(reference_file("paper_tables.json")) as f:
        paper = json.load(f)
    print()
    print(table2(results, sequence.sequence, paper))
    for mode, result in results.items():
        if mode != "none":
            errors = "; ".join(f"{e['action']} taken for {e['predicted']} at {e['t']:.1f} s"
                               for e in result["recognition_errors"]) or "none"
            print(f"recognition errors ({mode}): {errors}")
    print(f"recordings: {folder}/sequence{sequence.sequence}_<mode>/game.html (open in a "
          f"browser), timeline.png, diagram.svg")
    return 1 if failed else 0


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog=command_prog("demo"), description=__doc__.split("\n\n")[0])
    p.add_argument("--out", default="out")
    p.add_argument("--variant", type=int, default=0, help="block-world Hide variant")
    p.add_argument("--sequence", default="sequence1",
                   help="a sequence file, or a shipped one's name (default sequence1)")
    p.add_argument("--modes", default="none,sec,esec")
    p.add_argument("--no-hide", action="store_true", help="skip the block-world Hide")
    args = p.parse_args(argv)
    try:   # a bad --out fails before the simulations, not after the first
        for name in ("hide_esec.json", "game/sequence1_none.json"):
            check_output_path(os.path.join(args.out, name))
    except OutputError as e:
        print(f"demo: {e}", file=sys.stderr)
        return 2
    status = 0 if args.no_hide else hide_demo(args)
    return play_game(args) or status


def hide_demo(args) -> int:
    record = os.path.join(args.out, "hide.html")
    svg = os.path.join(args.out, "hide_diagram.svg")

    def progress(t, end):
        print(f"\rsimulating hide (camera, variant {args.variant}): {t:5.1f} / {end:.1f} s",
              end="", file=sys.stderr, flush=True)

    run = simulate_scene("hide", args.variant, "camera", record=record, svg=svg, progress=progress)
    print(file=sys.stderr)
    print(format_esec(run.esec))
    print()
    print(compare_with_figure1(run.esec))
    from esec_drake.cli.encode import format_prediction, prediction_entry
    from esec_drake.prediction.library import DEFAULT_LIBRARY, load_library
    for mode in ("esec", "sec"):   # Figure 1: the ESEC knows the Hide at C4
        chain = run.esec if mode == "esec" else run.esec.sec()
        print(format_prediction(prediction_entry(load_library(DEFAULT_LIBRARY, mode), chain), chain))
    path = os.path.join(args.out, "hide_esec.json")
    write_json(path, run.esec.to_json())
    print(f"\nsimulated {run.sim_time:.1f} s in {run.wall_time:.1f} s "
          f"(real-time factor {run.sim_time / run.wall_time:.1f})")
    print(f"wrote {path}, {record} (open in a browser), "
          f"{svg if os.path.exists(svg) else os.path.splitext(svg)[0] + '.dot'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
