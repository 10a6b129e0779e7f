"""Encode observed manipulation as an event chain.

    esec encode TRACKS.json [--sec] [--json OUT.json] [--predict [--library PATH]]
    esec encode --scene hide [--variant N] [--perception camera|oracle]
                [--sec] [--json OUT.json] [--record OUT.html] [--svg OUT.svg]
                [--predict [--library PATH]]

A tracks file (format esec-tracks/1, see README) is replayed through the same
Relations -> EsecAccumulator Systems that watch the simulated block world. The chain is
printed in the layout of the paper's Figure 1 and written as esec/1 JSON. Bad input ends
with exit status 2 and one line on stderr; no output file is written then.

``--predict`` predicts the action from the chain with a template library (ESEC mode, SEC
mode with ``--sec``): by default the committed one built by ``esec study
--build-library``, ``libraries/block_world_esec.json`` / ``libraries/block_world_sec.json``;
``--library PATH`` names another pair (``<stem>_esec.json`` / ``<stem>_sec.json``, see
sequences/study.py). The JSON gains ``"prediction": {"action", "column", "t", "P",
"mode"}``: ``column`` is 0-based (in the SEC with ``--sec``), ``t`` the deciding column's
time on the input's clock, ``P = (1 - (t - t_first) / tot) * 100`` with ``t_first`` the
chain's first column (the hand's first appearance); all null (``action`` too) when no
action is predicted. A missing or bad library is exit status 2 with one line.
"""
from __future__ import annotations

import argparse
import sys

from esec_drake.cli.main import prog as command_prog
from esec_drake.event_chain.esec_table import format_esec
from esec_drake.output_files import write_json
from esec_drake.perception.tracks_file import TracksError, load_tracks

EXIT_BAD_INPUT = 2


class InputError(Exception):
    """Bad input from the command line: reported as one line, exit status 2."""


def parse_args(argv):
    p = argparse.ArgumentParser(prog=command_prog("encode"), description=__doc__.split("\n\n")[0])
    p.add_argument("tracks", nargs="?", help="an esec-tracks/1 JSON file")
    p.add_argument("--scene", help="simulate a block-world scene instead (e.g. hide)")
    p.add_argument("--variant", type=int, default=0, help="scene variant (default 0)")
    p.add_argument("--perception", default="camera", help="camera (default) or oracle")
    p.add_argument("--sec", action="store_true", help="the SEC: T/N rows, T/N-change columns")
    p.add_argument("--json", metavar="OUT.json", help="write the chain as esec/1 JSON")
    p.add_argument("--record", metavar="OUT.html", help="scene: save a Meshcat recording")
    p.add_argument("--svg", metavar="OUT.svg", help="scene: draw the Diagram")
    p.add_argument("--predict", action="store_true",
                   help="predict the action with the template library")
    p.add_argument("--library", metavar="PATH",
                   help="library for --predict (default libraries/block_world.json: "
                        "its _esec.json / _sec.json files)")
    return p.parse_args(argv)


def load_prediction_library(args):
    """The library --predict uses (mode from --sec), or None without --predict."""
    if args.library is not None and not args.predict:
        raise InputError("--library needs --predict")
    if not args.predict:
        return None
    from esec_drake.prediction.library import DEFAULT_LIBRARY, LibraryError, load_library
    try:
        return load_library(args.library or DEFAULT_LIBRARY, "sec" if args.sec else "esec")
    except LibraryError as e:
        raise InputError(str(e))


def prediction_entry(library, esec) -> dict:
    """``"prediction"`` of the output JSON: the causal prediction over the whole chain."""
    from esec_drake.prediction.predictor_core import predict, predictive_power
    pred = predict(library, esec)
    if pred.action is None:
        return {"action": None, "column": None, "t": None, "P": None, "mode": library.mode}
    t0 = esec.columns[0].t
    P = predictive_power(pred.t - t0, esec.tot)
    return {"action": pred.action, "column": pred.column, "t": round(pred.t, 6),
            "P": None if P is None else round(P, 3), "mode": library.mode}


def format_prediction(entry: dict, esec) -> str:
    mode = entry["mode"].upper()
    if entry["action"] is None:
        return f"prediction ({mode}): unknown (no class stood out before the chain ended)"
    dt = entry["t"] - esec.columns[0].t
    P = "n/a (no Tot)" if entry["P"] is None else f"{entry['P']:.1f}"
    return (f"prediction ({mode}): {entry['action']} at column C{entry['column']}, "
            f"t = {entry['t']:.2f} s ({dt:.2f} s after the hand appeared), P = {P}")


def run(args) -> dict:
    if (args.tracks is None) == (args.scene is None):
        raise InputError("give either a TRACKS.json file or --scene NAME")
    library = load_prediction_library(args)  # before any work: a bad library writes nothing
    if args.tracks is not None:
        from esec_drake.diagrams.esec_pipeline import encode_tracks
        try:
            esec = encode_tracks(load_tracks(args.tracks))
        except FileNotFoundError:
            raise InputError(f"{args.tracks}: no such file")
        except TracksError as e:
            raise InputError(str(e))
    else:
        from esec_drake.diagrams.block_world import PERCEPTIONS, SCENES, simulate_scene
        if args.scene not in SCENES:
            raise InputError(f"unknown scene {args.scene!r}; valid scenes: {', '.join(sorted(SCENES))}")
        if args.perception not in PERCEPTIONS:
            raise InputError(f"unknown perception {args.perception!r}; valid: {', '.join(PERCEPTIONS)}")
        if args.variant < 0:
            raise InputError(f"--variant must be >= 0, got {args.variant}")
        esec = simulate_scene(args.scene, args.variant, args.perception,
                              record=args.record, svg=args.svg).esec
    if args.sec:
        esec = esec.sec()
    print(format_esec(esec, sec=args.sec))
    data = esec.to_json()
    if library is not None:
        if not esec.columns:
            data["prediction"] = {"action": None, "column": None, "t": None, "P": None,
                                  "mode": library.mode}
            print(f"prediction ({library.mode.upper()}): unknown (the chain has no columns)")
        else:
            data["prediction"] = prediction_entry(library, esec)
            print(format_prediction(data["prediction"], esec))
    if args.json:
        write_json(args.json, data)
        print(f"wrote {args.json}")
    return data


def main(argv=None) -> int:
    try:
        run(parse_args(argv))
    except InputError as e:
        print(f"error: {e}", file=sys.stderr)
        return EXIT_BAD_INPUT
    return 0


if __name__ == "__main__":
    sys.exit(main())
