"""The main job until the robot cell lands: the block-world Hide, watched by the camera.

    python -m sequences.demo [--out DIR] [--variant N]

Simulates the Hide (sequences/scenes/block_world.yaml) with the depth camera, prints its
ESEC in the layout of the paper's Figure 1, compares it with the figure, says when the
committed libraries predict it (ESEC and SEC), and writes
DIR/hide_esec.json, a self-contained Meshcat recording DIR/hide.html and the Diagram
DIR/hide_diagram.svg (default DIR: out/).
"""
from __future__ import annotations

import argparse
import json
import os
import sys

from diagrams.block_world import simulate_scene
from sequences.encode import write_json_atomically
from systems.esec_table import format_esec

REFERENCE = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                         "reference", "figure1_hide_esec.json")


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
    for k, (r, c) in enumerate(zip(ref, esec.columns)):
        for sub in ("ssr", "dsr"):
            for pair, want, got in zip(esec.pairs, r[sub], getattr(c, sub)):
                if want != got:
                    lines.append(f"  C{k} {sub.upper()} {pair}: figure {want}, ours {got}")
    return "\n".join(lines)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m sequences.demo", description=__doc__.split("\n\n")[0])
    p.add_argument("--out", default="out")
    p.add_argument("--variant", type=int, default=0)
    args = p.parse_args(argv)
    os.makedirs(args.out, exist_ok=True)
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
    from sequences.encode import format_prediction, prediction_entry
    from sequences.study import DEFAULT_LIBRARY, load_library
    for mode in ("esec", "sec"):   # Figure 1: the ESEC knows the Hide at C4
        chain = run.esec if mode == "esec" else run.esec.sec()
        print(format_prediction(prediction_entry(load_library(DEFAULT_LIBRARY, mode), chain), chain))
    path = os.path.join(args.out, "hide_esec.json")
    write_json_atomically(path, run.esec.to_json())
    print(f"\nsimulated {run.sim_time:.1f} s in {run.wall_time:.1f} s "
          f"(real-time factor {run.sim_time / run.wall_time:.1f})")
    print(f"wrote {path}, {record} (open in a browser), "
          f"{svg if os.path.exists(svg) else os.path.splitext(svg)[0] + '.dot'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
