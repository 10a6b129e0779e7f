"""Write the held-out recording grid: 10 actions x 6 pauses x 3 speeds = 180 files.

    .venv/bin/python tests/recordings/make_recordings.py OUT_DIR [--pauses 0.1,0.7] [--speeds 1.0]
        [--actions hide,cut]

One ``esec-tracks/1`` JSON per recording, named ``<action>_p<pause>_s<speed>.json``; each
is read back with ``esec_drake.perception.tracks_file.load_tracks`` after writing.
"""
from __future__ import annotations

import argparse
import json
import os
import sys

from esec_drake.perception.tracks_file import load_tracks

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import scripted_actions as sa  # noqa: E402

PAUSES = (0.1, 0.2, 0.4, 0.7, 1.0, 1.5)
SPEEDS = (0.8, 1.0, 1.3)


def write_grid(out_dir: str, actions=sa.ACTIONS, pauses=PAUSES, speeds=SPEEDS) -> list[str]:
    """Write (and check by loading) every recording of the grid; returns the paths."""
    os.makedirs(out_dir, exist_ok=True)
    paths = []
    for action in actions:
        for pause in pauses:
            for speed in speeds:
                path = os.path.join(out_dir, sa.file_name(action, pause, speed))
                data = sa.make_json(action, pause, speed)
                tmp = path + ".part"
                with open(tmp, "w") as f:
                    json.dump(data, f, separators=(",", ":"))
                os.replace(tmp, path)
                load_tracks(path)  # raises TracksError naming the problem
                paths.append(path)
    return paths


def _floats(text: str) -> tuple[float, ...]:
    return tuple(float(v) for v in text.split(",") if v)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out_dir")
    parser.add_argument("--actions", default=",".join(sa.ACTIONS))
    parser.add_argument("--pauses", type=_floats, default=PAUSES)
    parser.add_argument("--speeds", type=_floats, default=SPEEDS)
    args = parser.parse_args(argv)
    actions = tuple(a for a in args.actions.split(",") if a)
    paths = write_grid(args.out_dir, actions, args.pauses, args.speeds)
    print(f"wrote {len(paths)} recordings to {args.out_dir}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
