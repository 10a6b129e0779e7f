"""Encode observed manipulation as an event chain.

    esec encode TRACKS.json [--sec] [--json OUT.json] [--predict [--library PATH]]
    esec encode --scene hide [--variant N] [--perception camera|oracle]
                [--sec] [--json OUT.json] [--record OUT.html] [--svg OUT.svg]
                [--predict [--library PATH]]
                [--export-tracks OUT.json [--export-decimals N]]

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

``--export-tracks OUT.json`` (with ``--scene``) writes what the scene's perception
front-end saw as an esec-tracks/1 file: every frame the chain read (the camera rate,
from t = 0), each visible object's box (the oracle's, or the camera's segmented boxes),
the ``destroyed`` marks of split objects, and the ``view`` of the scene's camera. Times
are exact; boxes too, unless ``--export-decimals N`` rounds them to N decimals of a
metre (4: 0.1 mm, as the shipped example; a box near a relation's threshold can then
cross it a frame earlier or later). With
the oracle, ``esec encode OUT.json`` gives the scene's chain again; the camera's chain
measures touching on point clouds, which the file does not carry, so its replay can
differ.

The shipped example ``examples/hide.tracks.json`` (the hide scene, variant 0, oracle,
0.1 mm; in a checkout sequences/examples/) is found by that name from any directory:
``esec encode examples/hide.tracks.json --predict``.
"""
from __future__ import annotations

import argparse
import json
import os
import sys

from esec_drake.cli.main import prog as command_prog
from esec_drake.event_chain.esec_table import format_esec
from esec_drake.output_files import OutputError, check_output_path, write_json, write_text
from esec_drake.perception.tracks_file import TracksError, load_tracks, tracks_to_json
from esec_drake.resources import scene_file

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
    p.add_argument("--export-tracks", metavar="OUT.json",
                   help="scene: write what the perception saw as an esec-tracks/1 file")
    p.add_argument("--export-decimals", type=int, metavar="N",
                   help="round the exported boxes to N decimals of a metre (4: 0.1 mm)")
    return p.parse_args(argv)


def tracks_path(name: str) -> str:
    """A tracks file given on the command line: a path, or a shipped example's name
    (``examples/hide.tracks.json`` or ``hide.tracks.json``) when no such file is here."""
    if os.path.isfile(name) or os.path.dirname(name) not in ("", "examples"):
        return name
    shipped = scene_file(os.path.join("examples", os.path.basename(name)))
    return shipped if os.path.isfile(shipped) else name


def tracks_text(tracks, decimals: int | None = None) -> str:
    """An esec-tracks/1 file of ``tracks``: the header, then one line per frame."""
    data = tracks_to_json(tracks)
    frames = data.pop("frames")
    if decimals is not None:
        for frame in frames:
            frame["boxes"] = {oid: [round(v, decimals) for v in box]
                              for oid, box in frame["boxes"].items()}
    head = json.dumps(data, allow_nan=False)
    lines = ",\n".join(json.dumps(frame, allow_nan=False) for frame in frames)
    return f'{head[:-1]}, "frames": [\n{lines}\n]}}\n'


def check_outputs(args) -> None:
    """Every output path, before any work: a bad one is bad input and writes nothing."""
    for option in ("json", "record", "svg", "export_tracks"):
        path = getattr(args, option)
        if path is not None:
            try:
                check_output_path(path)
            except OutputError as e:
                raise InputError(str(e)) from None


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
    if args.export_tracks is not None and args.scene is None:
        raise InputError("--export-tracks needs --scene (a tracks file is already tracks)")
    if args.export_decimals is not None and args.export_tracks is None:
        raise InputError("--export-decimals needs --export-tracks")
    if args.export_decimals is not None and not 0 <= args.export_decimals <= 9:
        raise InputError(f"--export-decimals must be 0..9, got {args.export_decimals}")
    check_outputs(args)
    library = load_prediction_library(args)  # before any work: a bad library writes nothing
    if args.tracks is not None:
        from esec_drake.diagrams.esec_pipeline import encode_tracks
        try:
            esec = encode_tracks(load_tracks(tracks_path(args.tracks)))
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
        scene = simulate_scene(args.scene, args.variant, args.perception, record=args.record,
                               svg=args.svg, keep_tracks=args.export_tracks is not None)
        esec = scene.esec
        if args.export_tracks is not None:
            write_text(args.export_tracks, tracks_text(scene.tracks, args.export_decimals))
            print(f"wrote {args.export_tracks} ({scene.tracks.frame_count} frames, "
                  f"{args.perception} boxes)")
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
