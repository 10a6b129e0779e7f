"""The main job: two robots chain five actions on each other's predictions (Table 2).

    esec demo [--out DIR] [--sequence sequence1] [--variant N]
              [--modes none,sec,esec] [--perception camera|oracle] [--no-hide]

First, briefly, the block-world Hide watched by the camera: its ESEC in the layout of the
paper's Figure 1, compared with the figure, and when the committed libraries predict it
(DIR/hide_esec.json, DIR/hide.html, DIR/hide_diagram.svg). Then the robots' game
(diagrams/robot_game.py) plays sequence 1 in the three modes -- no prediction, SEC, ESEC
-- and prints a Table-2 style table: our robots' completion times and P beside the
paper's robot and human columns. Each mode writes DIR/game/sequence<N>_<mode>.json and
DIR/game/sequence<N>_<mode>/ (game.html, diagram.svg, timeline.png). Default DIR: out/.
Every option, the sequence file and every output path are checked before the first
simulation (exit status 2 and one line); a game that ends unfinished makes the exit
status 1 (esec_drake.cli.common).
"""
from __future__ import annotations

import json
import os
import sys

from esec_drake.cli.common import (
    EXIT_UNFINISHED,
    BadInput,
    CommandParser,
    Outputs,
    add_perception,
    log,
    out_folder,
    quiet,
    run_main,
    sequence_arg,
    sequence_inputs,
    wrote,
)
from esec_drake.event_chain.esec_table import format_esec
from esec_drake.game.sequencer_core import MODES
from esec_drake.output_files import write_json
from esec_drake.resources import reference_file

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


def game_paths(out: str, sequence: int, mode: str) -> dict:
    """What one mode's game writes: its JSON, and in a folder of its own the recording,
    the Diagram and the timeline."""
    stem = os.path.join(out, "game", f"sequence{sequence}_{mode}")
    return {"json_path": stem + ".json", "record": os.path.join(stem, "game.html"),
            "svg": os.path.join(stem, "diagram.svg"),
            "timeline": os.path.join(stem, "timeline.png")}


def hide_paths(out: str) -> dict:
    return {"json": os.path.join(out, "hide_esec.json"),
            "record": os.path.join(out, "hide.html"),
            "svg": os.path.join(out, "hide_diagram.svg")}


def play_game(args, sequence) -> int:
    from esec_drake.cli.run import run as run_game
    results, failed = {}, False
    for mode in args.modes:
        def progress(t, report, mode=mode):
            if quiet():
                return
            done = sum(1 for e in report.state.end if e is not None)
            print(f"\rsequence {sequence.sequence}, {mode}: t = {t:5.1f} s, actions done "
                  f"{done}/{len(report.state.end)}", end="", file=sys.stderr, flush=True)
        paths = game_paths(args.out, sequence.sequence, mode)
        result = run_game(args.sequence, mode, progress=progress, perception=args.perception,
                          **paths)
        if not quiet():
            print(file=sys.stderr)
        results[mode] = result
        acts = ", ".join(f"{a['name']}" + (f" (predicted {a['predicted']} at {a['predicted_at']:.1f} s)"
                                            if a["predicted"] else "") for a in result["actions"])
        print(f"{mode:5}: {acts}")
        for e in result["recognition_errors"]:
            print(f"       recognition error: {e}")
        if result["failure"] or not result["finished"]:
            failed = True
            print(f"       UNFINISHED: {result['failure']['reason']}")
            log.error("%s, %s: unfinished: %s", args.sequence, mode, result["failure"]["reason"])
        completion = result["completion_time"]
        print(f"       completion {'-' if completion is None else f'{completion:.1f}'} s, "
              f"real-time factor {result['rtf']:.2f}")
        wrote(paths["json_path"], f"the {mode} game as JSON")
        wrote(os.path.dirname(paths["record"]) + os.sep,
              "game.html (Meshcat recording), diagram.svg, timeline.png")
    with open(reference_file("paper_tables.json")) as f:
        paper = json.load(f)
    print()
    print(table2(results, sequence.sequence, paper))
    for mode, result in results.items():
        if mode != "none":
            errors = "; ".join(f"{e['action']} taken for {e['predicted']} at {e['t']:.1f} s"
                               for e in result["recognition_errors"]) or "none"
            print(f"recognition errors ({mode}): {errors}")
    return EXIT_UNFINISHED if failed else 0


def parser() -> CommandParser:
    p = CommandParser("demo", __doc__)
    p.add_argument("--out", default="out", metavar="DIR",
                   help="the folder of every output (default out/)")
    p.add_argument("--variant", type=int, default=0,
                   help="the block-world Hide's variant, >= 0 (default 0: Figure 1's)")
    p.add_argument("--sequence", default="sequence1",
                   help="a sequence file, or a shipped one's name (default sequence1)")
    p.add_argument("--modes", default="none,sec,esec",
                   help=f"the game modes to play, comma-separated, each one of "
                   f"{', '.join(MODES)} (default all three)")
    add_perception(p)
    p.add_argument("--no-hide", action="store_true", help="skip the block-world Hide")
    return p


def check(args):
    """Everything before the first simulation: the modes, the variant, the sequence file
    and its cell file, every output path. Returns the sequence."""
    modes = [m.strip() for m in args.modes.split(",")]
    for m in modes:
        if m not in MODES:
            raise BadInput(f"--modes: unknown mode {m!r}; valid: {', '.join(MODES)}")
    if len(set(modes)) != len(modes):
        raise BadInput(f"--modes: a mode is named twice in {args.modes!r}")
    args.modes = modes
    if args.variant < 0:
        raise BadInput(f"--variant must be >= 0, got {args.variant}")
    out_folder(args.out)
    args.sequence, sequence = sequence_arg(args.sequence)
    from esec_drake.diagrams.robot_cell import CellBuildError
    from esec_drake.diagrams.robot_game import build_robot_game
    try:   # a few seconds: a cell Drake refuses must not wait until after the Hide
        build_robot_game(sequence, perception=args.perception)
    except CellBuildError as e:
        raise BadInput(f"{sequence.cell}: the robot cell cannot be built: {e}") from None
    outputs = Outputs(sequence_inputs(args.sequence, sequence))
    paths = [] if args.no_hide else list(hide_paths(args.out).values())
    for mode in modes:
        paths += list(game_paths(args.out, sequence.sequence, mode).values())
    for path in paths:
        outputs.add(path, "--out")
    return sequence


def main(argv=None) -> int:
    return run_main(parser(), demo, argv)


def demo(args) -> int:
    sequence = check(args)
    status = 0 if args.no_hide else hide_demo(args)
    return play_game(args, sequence) or status


def hide_demo(args) -> int:
    from esec_drake.diagrams.block_world import simulate_scene
    paths = hide_paths(args.out)

    def progress(t, end):
        if not quiet():
            print(f"\rsimulating hide ({args.perception}, variant {args.variant}): {t:5.1f} / "
                  f"{end:.1f} s", end="", file=sys.stderr, flush=True)

    run = simulate_scene("hide", args.variant, args.perception, record=paths["record"],
                         svg=paths["svg"], progress=progress)
    if not quiet():
        print(file=sys.stderr)
    print(format_esec(run.esec))
    print()
    print(compare_with_figure1(run.esec))
    from esec_drake.cli.encode import format_prediction, prediction_entry
    from esec_drake.prediction.library import DEFAULT_LIBRARY, load_library
    for mode in ("esec", "sec"):   # Figure 1: the ESEC knows the Hide at C4
        chain = run.esec if mode == "esec" else run.esec.sec()
        print(format_prediction(prediction_entry(load_library(DEFAULT_LIBRARY, mode), chain), chain))
    write_json(paths["json"], run.esec.to_json())
    print(f"\nsimulated {run.sim_time:.1f} s in {run.wall_time:.1f} s "
          f"(real-time factor {run.sim_time / run.wall_time:.1f})")
    wrote(paths["json"], "the Hide's ESEC as esec/1 JSON")
    wrote(paths["record"], "Meshcat recording of the Hide (open it in a browser)")
    svg = paths["svg"]
    wrote(svg if os.path.exists(svg) else os.path.splitext(svg)[0] + ".dot", "the Diagram")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
