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

import json
import os
import sys

from esec_drake.block_world.figure5_actions import known_actions
from esec_drake.cli.common import (
    BadInput,
    CommandParser,
    Outputs,
    add_perception,
    check_input_file,
    log,
    quiet,
    run_main,
    wrote,
)
from esec_drake.event_chain.esec_table import format_esec
from esec_drake.output_files import write_json, write_text
from esec_drake.perception.tracks_file import (
    MAX_FRAMES,
    MAX_OBJECTS,
    TracksError,
    default_clouds_path,
    load_tracks,
    tracks_to_json,
)
from esec_drake.resources import scene_file

SCENES = tuple(sorted(known_actions()))  # every block-world action is a scene (no Drake import)


def parser() -> CommandParser:
    p = CommandParser("encode", __doc__)
    p.add_argument("tracks", nargs="?", help="an esec-tracks/1 JSON file (its point clouds, "
                   "if any, beside it as <stem>.clouds.npz); at most "
                   f"{MAX_FRAMES:,} frames and {MAX_OBJECTS} objects")
    p.add_argument("--scene", choices=SCENES, help="simulate a block-world scene instead")
    p.add_argument("--variant", type=int, default=0, help="scene variant, >= 0 (default 0: "
                   "the nominal scene)")
    add_perception(p)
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
                   help="round the exported boxes to N decimals of a metre, 0..9 (4: 0.1 mm)")
    return p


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
    """Every output path, before any work: a bad one, or one naming an input, is bad
    input and writes nothing."""
    inputs = []
    if args.tracks is not None:
        inputs = [args.tracks, default_clouds_path(args.tracks)]
    if args.predict:
        from esec_drake.prediction.library import DEFAULT_LIBRARY, library_paths
        inputs += library_paths(args.library or DEFAULT_LIBRARY).values()
    outputs = Outputs(inputs)
    for option in ("json", "record", "svg", "export_tracks"):
        outputs.add(getattr(args, option), "--" + option.replace("_", "-"))


def load_prediction_library(args):
    """The library --predict uses (mode from --sec), or None without --predict."""
    if args.library is not None and not args.predict:
        raise BadInput("--library needs --predict")
    if args.library is not None and not args.library.strip():
        raise BadInput("--library: give a library path (without it: the committed one)")
    if not args.predict:
        return None
    from esec_drake.prediction.library import DEFAULT_LIBRARY, LibraryError, load_library
    try:
        return load_library(args.library or DEFAULT_LIBRARY, "sec" if args.sec else "esec")
    except LibraryError as e:
        raise BadInput(str(e)) from None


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
        raise BadInput("give either a TRACKS.json file or --scene NAME")
    if args.tracks is not None:
        args.tracks = tracks_path(args.tracks)
        for option in ("record", "svg", "export_tracks"):
            if getattr(args, option) is not None:
                raise BadInput(f"--{option.replace('_', '-')} needs --scene (it records a "
                               "simulation)")
    if args.export_decimals is not None and args.export_tracks is None:
        raise BadInput("--export-decimals needs --export-tracks")
    if args.export_decimals is not None and not 0 <= args.export_decimals <= 9:
        raise BadInput(f"--export-decimals must be 0..9, got {args.export_decimals}")
    if args.variant < 0:
        raise BadInput(f"--variant must be >= 0, got {args.variant}")
    check_outputs(args)
    library = load_prediction_library(args)  # before any work: a bad library writes nothing
    if args.tracks is not None:
        from esec_drake.diagrams.esec_pipeline import encode_tracks
        check_input_file(args.tracks, "a tracks file")
        try:
            esec = encode_tracks(load_tracks(args.tracks))
        except TracksError as e:
            raise BadInput(str(e)) from None
        except OSError as e:
            raise BadInput(f"{e.filename or args.tracks}: {e.strerror or e}") from None
    else:
        from esec_drake.diagrams.block_world import simulate_scene
        if not quiet():
            log.info("simulating %s, variant %d, %s perception", args.scene, args.variant,
                     args.perception)
        scene = simulate_scene(args.scene, args.variant, args.perception, record=args.record,
                               svg=args.svg, keep_tracks=args.export_tracks is not None)
        esec = scene.esec
        if args.record:
            wrote(args.record, "Meshcat recording of the scene (open it in a browser)")
        if args.svg:
            wrote(args.svg, "the Diagram")
        if args.export_tracks is not None:
            write_text(args.export_tracks, tracks_text(scene.tracks, args.export_decimals))
            wrote(args.export_tracks, f"esec-tracks/1, {scene.tracks.frame_count} frames, "
                  f"{args.perception} boxes")
    if args.sec:
        esec = esec.sec()
    data = esec.to_json()
    lines = [format_esec(esec, sec=args.sec)]
    if library is not None:
        if not esec.columns:
            data["prediction"] = {"action": None, "column": None, "t": None, "P": None,
                                  "mode": library.mode}
            lines.append(f"prediction ({library.mode.upper()}): unknown (the chain has no "
                         "columns)")
        else:
            data["prediction"] = prediction_entry(library, esec)
            lines.append(format_prediction(data["prediction"], esec))
    if args.json:   # before the terminal output: a closed pipe must not lose the file
        write_json(args.json, data)
        wrote(args.json, "the chain as esec/1 JSON" + (", with the prediction" if library
                                                       else ""))
    print("\n".join(lines))
    return data


def main(argv=None) -> int:
    return run_main(parser(), run_command, argv)


def run_command(args) -> None:
    run(args)


if __name__ == "__main__":
    sys.exit(main())
