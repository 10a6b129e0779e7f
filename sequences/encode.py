"""Encode observed manipulation as an event chain.

    python -m sequences.encode TRACKS.json [--sec] [--json OUT.json]
    python -m sequences.encode --scene hide [--variant N] [--perception camera|oracle]
                               [--sec] [--json OUT.json] [--record OUT.html] [--svg OUT.svg]

A tracks file (format esec-tracks/1, see README) is replayed through the same
Relations -> EsecAccumulator Systems that watch the simulated block world. The chain is
printed in the layout of the paper's Figure 1 and written as esec/1 JSON. Bad input ends
with exit status 2 and one line on stderr; no output file is written then.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile

from systems.esec_table import format_esec
from systems.tracks_file import TracksError, load_tracks

EXIT_BAD_INPUT = 2


class InputError(Exception):
    """Bad input from the command line: reported as one line, exit status 2."""


def write_json_atomically(path: str, data: dict) -> None:
    """Write JSON so that a reader never sees a half-written file."""
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=folder, suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as f:
            json.dump(data, f, indent=1)
            f.write("\n")
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes it private
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


def parse_args(argv):
    p = argparse.ArgumentParser(prog="python -m sequences.encode", description=__doc__.split("\n\n")[0])
    p.add_argument("tracks", nargs="?", help="an esec-tracks/1 JSON file")
    p.add_argument("--scene", help="simulate a block-world scene instead (e.g. hide)")
    p.add_argument("--variant", type=int, default=0, help="scene variant (default 0)")
    p.add_argument("--perception", default="camera", help="camera (default) or oracle")
    p.add_argument("--sec", action="store_true", help="the SEC: T/N rows, T/N-change columns")
    p.add_argument("--json", metavar="OUT.json", help="write the chain as esec/1 JSON")
    p.add_argument("--record", metavar="OUT.html", help="scene: save a Meshcat recording")
    p.add_argument("--svg", metavar="OUT.svg", help="scene: draw the Diagram")
    return p.parse_args(argv)


def run(args) -> dict:
    if (args.tracks is None) == (args.scene is None):
        raise InputError("give either a TRACKS.json file or --scene NAME")
    if args.tracks is not None:
        from diagrams.esec_pipeline import encode_tracks
        try:
            esec = encode_tracks(load_tracks(args.tracks))
        except FileNotFoundError:
            raise InputError(f"{args.tracks}: no such file")
        except TracksError as e:
            raise InputError(str(e))
    else:
        from diagrams.block_world import PERCEPTIONS, SCENES, simulate_scene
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
    if args.json:
        write_json_atomically(args.json, data)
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
