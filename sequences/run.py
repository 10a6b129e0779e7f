"""Two robots play the paper's game: a five-action sequence, each predicting the other.

    esec run SCENARIO.yaml [--mode none|sec|esec] [--perception camera|oracle]
             [--json OUT.json] [--record OUT.html] [--svg OUT.svg] [--timeline OUT.png]
             [--predict-among library|remaining]

SCENARIO is a sequence file (sequences/sequence1.yaml ... sequence3.yaml: Table 2's
three sequences on the configurations of Figure 8). The whole game runs in one Diagram
stepped by the simulator (diagrams/robot_game.py): the acting robot does its action,
the other watches it through the camera pipeline and starts the next action when its
Predictor recognises the current one (``esec`` / ``sec``) or when it ends (``none``),
never before its own previous action has ended. The observer predicts among all the
block-world library's classes (``library``, the default) or only among the sequence's
actions not yet done (``--predict-among remaining``).

Writes ``{"sequence", "mode", "completion_time", "no_prediction_time", "P", "actions":
[{"name", "agent", "start", "end", "predicted", "predicted_at"}], "recognition_errors",
"failure", "rtf"}``: ``completion_time`` runs from the first action's start to the last
action's end, ``no_prediction_time`` is the sum of the actions' own durations (the
sequence played one action after the other: what ``--mode none`` takes), ``P = (1 -
completion / no_prediction) * 100``. ``--record`` saves the Meshcat recording,
``--svg`` the Diagram, ``--timeline`` the game as the paper's Figure 4 (top). A run that
ends unfinished (a failed action, or the scenario's timeout) says why in ``failure``
(which action or "timeout", why, when) and on stderr; the files are still written and
the exit status is 1. Bad input (the scenario, its cell file, an option, an output
path): exit status 2 and one line naming the file and the field, before anything is
built (esec_drake.cli.common).
"""
import argparse
import os
import sys

from esec_drake.cli.common import (
    EXIT_UNFINISHED,
    BadInput,
    CommandParser,
    Outputs,
    add_perception,
    log,
    quiet,
    run_main,
    sequence_arg,
    sequence_inputs,
    wrote,
)
from esec_drake.diagrams.robot_cell import CellBuildError
from esec_drake.diagrams.robot_game import MODES, PREDICT_AMONG, load_sequence, simulate_game
from esec_drake.output_files import save_figure, write_json


def _figure_path(path: str) -> str:
    if os.path.splitext(path)[1].lower() not in (".png", ".svg", ".pdf"):
        raise argparse.ArgumentTypeError(f"{path!r}: a figure file needs .png, .svg or .pdf")
    return path


def parser() -> CommandParser:
    p = CommandParser("run", __doc__)
    p.add_argument("scenario", help="a sequence file, or a shipped one's name "
                   "(sequence1, sequence2, sequence3)")
    p.add_argument("--mode", choices=MODES, default=None,
                   help="when the observer starts its next action: at the end (none), on "
                   "the SEC's or the ESEC's prediction (default: the file's)")
    add_perception(p)
    p.add_argument("--json", metavar="OUT.json", help="the result as JSON")
    p.add_argument("--record", metavar="OUT.html", help="the Meshcat recording of the game")
    p.add_argument("--svg", metavar="OUT.svg", help="the Diagram, drawn")
    p.add_argument("--timeline", metavar="OUT.png", type=_figure_path,
                   help="the game's timeline (the paper's Figure 4, top)")
    p.add_argument("--predict-among", default=None, choices=PREDICT_AMONG,
                   help="the classes the observer predicts among: every class of the "
                   "library, or the actions not yet done (default: the file's)")
    return p


def overrides(mode=None, predict_among=None) -> dict:
    """The scenario fields the command line sets (None: the file's)."""
    given = {"mode": mode, "predict_among": predict_among}
    return {k: v for k, v in given.items() if v is not None}


def game_json(run) -> dict:
    report = run.report.to_json()
    actions = report["actions"]
    durations = [a["end"] - a["start"] for a in actions if a["start"] is not None and a["end"] is not None]
    completion = None
    if report["finished"]:
        completion = max(a["end"] for a in actions) - actions[0]["start"]
    no_prediction = sum(durations) if report["finished"] else None
    P = (1.0 - completion / no_prediction) * 100.0 if completion and no_prediction else None
    failure = report["failure"]
    if run.fault is not None and failure is None:
        failure = {"what": run.fault.what, "object": run.fault.object, "t": round(run.fault.t, 3),
                   "reason": run.fault.message()}
    if failure is None and not report["finished"]:
        done = sum(1 for a in actions if a["end"] is not None)
        failure = {"what": "timeout", "t": round(run.sim_time, 3),
                   "reason": f"the game had not finished at its timeout of "
                   f"{run.sequence.timeout:g} s ({done} of {len(actions)} actions done)"}
    return {"sequence": run.sequence.sequence, "mode": run.sequence.mode,
            "predict_among": run.sequence.predict_among,
            "actions_in_order": list(run.sequence.actions),
            "completion_time": None if completion is None else round(completion, 3),
            "no_prediction_time": None if no_prediction is None else round(no_prediction, 3),
            "P": None if P is None else round(P, 2),
            "actions": actions, "recognition_errors": report["recognition_errors"],
            "failure": failure, "finished": report["finished"],
            "sim_time": round(run.sim_time, 3), "wall_time": round(run.wall_time, 2),
            "rtf": round(run.rtf, 3), "esecs": [e.to_json() for e in run.esecs]}


def plot_timeline(result: dict, path: str) -> None:
    """Figure 4 (top) style: one row per agent, a bar per action, an arrow where the
    observer acted on its prediction (red, with the predicted action, when it was wrong)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    agents = []
    for a in result["actions"]:
        if a["agent"] not in agents:
            agents.append(a["agent"])
    fig, ax = plt.subplots(figsize=(10, 2.6))
    for a in result["actions"]:
        if a["start"] is None:
            continue
        row = agents.index(a["agent"])
        end = a["end"] if a["end"] is not None else result["sim_time"]
        ax.barh(row, end - a["start"], left=a["start"], height=0.5, edgecolor="white",
                color="0.2" if row == 0 else "#d43f8d")
        ax.text(0.5 * (a["start"] + end), row, a["name"], color="white", ha="center",
                va="center", fontsize=8)
        if a["predicted_at"] is not None:
            other = 1 - row
            wrong = a["predicted"] != a["name"]
            color = "tab:red" if wrong else "tab:blue"
            ax.annotate("", xy=(a["predicted_at"], other - 0.3), xytext=(a["predicted_at"], row),
                        arrowprops=dict(arrowstyle="->", linestyle="--", color=color))
            if wrong:
                ax.text(a["predicted_at"], 0.5, f" {a['predicted']}?", color=color,
                        ha="left", va="center", fontsize=8)
    ax.set_yticks(range(len(agents)), [f"{g} robot" for g in agents])
    ax.set_xlabel("time [s]")
    title = f"sequence {result['sequence']}, {result['mode']}"
    if result["completion_time"] is not None:
        title += f": {result['completion_time']:.1f} s (P {result['P']:.1f})"
    ax.set_title(title)
    ax.invert_yaxis()
    fig.tight_layout()
    save_figure(fig, path, dpi=120)
    plt.close(fig)


def run(path: str, mode: str | None = None, json_path: str | None = None, progress=None,
        predict_among: str | None = None, record: str | None = None,
        svg: str | None = None, timeline: str | None = None,
        perception: str | None = None) -> dict:
    sequence = load_sequence(path, **overrides(mode, predict_among))
    result = game_json(simulate_game(sequence, record=record, svg=svg, progress=progress,
                                     perception=perception))
    if timeline:
        plot_timeline(result, timeline)
    if json_path:
        write_json(json_path, result)
    return result


def main(argv=None) -> int:
    return run_main(parser(), play, argv)


def play(args) -> int:
    args.scenario, scenario = sequence_arg(args.scenario, **overrides(args.mode,
                                                                       args.predict_among))
    outputs = Outputs(sequence_inputs(args.scenario, scenario))
    for option in ("json", "record", "svg", "timeline"):   # before the game, not after
        outputs.add(getattr(args, option), f"--{option}")

    def progress(t, report):
        if quiet():
            return
        done = sum(1 for e in report.state.end if e is not None)
        print(f"\r  t={t:5.1f} s  actions done {done}/{len(report.state.end)}", end="",
              file=sys.stderr, flush=True)

    try:
        result = run(args.scenario, args.mode, args.json, progress, args.predict_among,
                     args.record, args.svg, args.timeline, args.perception)
    except CellBuildError as e:   # raised as the Diagram is built, before it runs
        raise BadInput(f"{scenario.cell}: the robot cell cannot be built: {e}") from None
    if not quiet():
        print(file=sys.stderr)
    among = ("every class of the library" if result["predict_among"] == "library"
             else "the actions not yet done")
    print(f"sequence {result['sequence']} ({', '.join(result['actions_in_order'])}), mode "
          f"{result['mode']}, {args.perception} perception, predicting among {among}")
    for a in result["actions"]:
        pred = f"predicted {a['predicted']} at {a['predicted_at']:.1f} s" if a["predicted"] else "not predicted"
        span = (f"{a['start']:6.1f} - {a['end']:6.1f} s" if a["end"] is not None
                else "not finished" if a["start"] is not None else "not started")
        print(f"  {a['name']:11} {a['agent']:5} {span}  {pred}")
    if result["completion_time"] is not None:
        print(f"  completion {result['completion_time']:.1f} s, without prediction "
              f"{result['no_prediction_time']:.1f} s, P {result['P']:.1f}")
    for e in result["recognition_errors"]:
        print(f"  recognition error: {e}")
    print(f"  real-time factor {result['rtf']:.2f}")
    for option, what in (("json", "the game as JSON"), ("record", "Meshcat recording of the "
                         "game (open it in a browser)"), ("svg", "the Diagram"),
                         ("timeline", "the game's timeline")):
        if getattr(args, option):
            wrote(getattr(args, option), what)
    if result["failure"]:
        log.error("%s: unfinished: %s", args.scenario, result["failure"]["reason"])
        return EXIT_UNFINISHED
    return 0


if __name__ == "__main__":
    sys.exit(main())
