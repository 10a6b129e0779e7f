"""Encode every held-out recording and predict it with the ESEC and SEC libraries.

    .venv/bin/python tests/recordings/evaluate.py OUT_DIR [--json SUMMARY.json] [--commit REV]
        [--library PATH] [--modes esec,sec[,hmm]]

Reads every ``*.json`` tracks file in OUT_DIR (as written by make_recordings.py),
encodes it with the project's pipeline (``encode_tracks``), predicts its action causally
with the default template library (or ``--library PATH``'s, as ``esec study --library``
writes them: ``<stem>_esec.json``, ``<stem>_sec.json``, ``<stem>_hmm.json``) in ESEC
mode (on the chain), SEC mode (on ``esec.sec()``) and, with ``--modes ...,hmm``, by the
HMM baseline, and prints per action correct / wrong / unknown (with
the classes the wrong ones were taken for), per pause, per speed and per demonstrator
where the files say them, the totals, and a JSON summary (last line, or to --json).

The code evaluated is whatever ``esec_drake`` imports (the checkout's working tree, with
any uncommitted edits). ``--commit REV`` evaluates a committed revision instead: it is
extracted with ``git archive`` into a temporary folder (the checkout is not touched) and
that revision's evaluate.py runs with ``esec_drake`` imported from there.
"""
from __future__ import annotations

import argparse
import glob
import json
import os
import re
import subprocess
import sys
from collections import Counter, defaultdict

from esec_drake.block_world.actions import ACTIONS
from esec_drake.diagrams.esec_pipeline import encode_tracks
from esec_drake.perception.tracks_file import load_tracks
from esec_drake.prediction.library import ALL_MODES, LibraryError, load_library, predict_chain

_NAME = re.compile(r"(?P<action>[a-z_]+)_p(?P<pause>[0-9.]+)_s(?P<speed>[0-9.]+)\.json$")
MODES = ("esec", "sec")   # the default --modes; "hmm" adds the HMM baseline
GROUPS = ("pause", "speed", "demonstrator")   # the tables by what a recording varies


def _label(path: str) -> tuple[str, float | None, float | None, str | None]:
    """(true action, pause, speed, demonstrator) from the file's ``recording`` (or
    ``meta``, as the demonstrators set writes it) note or its name."""
    with open(path) as f:
        data = json.load(f)
    note = data.get("recording") or data.get("meta") or {}
    name = os.path.basename(path)
    m = _NAME.search(name)
    # or a name that starts with the action: <action>_<anything>.json
    prefix = next((a for a in sorted(ACTIONS, key=len, reverse=True) if name.startswith(a + "_")), None)
    action = note.get("action") or (m and m.group("action")) or prefix
    if not action:
        raise ValueError(f"{path}: cannot tell the action (no 'recording' note, name not "
                         "<action>_p<pause>_s<speed>.json or <action>_*.json)")
    pause = note.get("pause", float(m.group("pause")) if m else None)
    speed = note.get("speed", float(m.group("speed")) if m else None)
    return action, pause, speed, note.get("demonstrator")


def load_libraries(path: str | None = None, modes=MODES) -> dict:
    """{mode: library} of library PATH (None: the default one); LibraryError if missing."""
    return {mode: load_library(path, mode) for mode in modes}


def evaluate(paths: list[str], libraries: dict | None = None) -> list[dict]:
    """One result per recording: label, chain length, and per mode action/column/t/P."""
    libraries = libraries or load_libraries()
    results = []
    for path in paths:
        action, pause, speed, demonstrator = _label(path)
        tracks = load_tracks(path)
        esec = encode_tracks(tracks)
        row = {"file": os.path.basename(path), "action": action, "pause": pause,
               "speed": speed, "demonstrator": demonstrator, "columns": len(esec.columns),
               "tot": esec.tot}
        for mode, library in libraries.items():
            p = predict_chain(library, esec)
            t_after = None if p.t is None else p.t - float(tracks.times[tracks.visible[:, 0].argmax()])
            row[mode] = {"predicted": p.action, "column": p.column,
                         "t": p.t, "t_after_hand": t_after,
                         "outcome": ("unknown" if p.action is None
                                     else "correct" if p.action == action else "wrong")}
        results.append(row)
    return results


def _group_order(item):
    """Numbers in order, then names in order, then None (not known)."""
    k = item[0]
    return (k is None, isinstance(k, str), k if isinstance(k, (int, float)) else str(k))


def summarise(results: list[dict]) -> dict:
    """Counts per action (with the wrong classes), per pause, per speed, per
    demonstrator and in total."""
    out: dict = {"recordings": len(results)}
    for mode in [m for m in results[0] if m in ALL_MODES] if results else []:
        per_action: dict = defaultdict(lambda: {"correct": 0, "wrong": 0, "unknown": 0,
                                                "wrong_as": Counter()})
        by = {key: defaultdict(Counter) for key in GROUPS}
        total = Counter()
        for r in results:
            o = r[mode]["outcome"]
            cell = per_action[r["action"]]
            cell[o] += 1
            if o == "wrong":
                cell["wrong_as"][r[mode]["predicted"]] += 1
            for key in GROUPS:
                by[key][r[key]][o] += 1
            total[o] += 1
        out[mode] = {
            "total": {k: total[k] for k in ("correct", "wrong", "unknown")},
            "per_action": {a: {**{k: v for k, v in c.items() if k != "wrong_as"},
                               "wrong_as": dict(c["wrong_as"].most_common())}
                           for a, c in per_action.items()},
            **{f"per_{key}": {str(k): {o: v[o] for o in ("correct", "wrong", "unknown")}
                              for k, v in sorted(by[key].items(), key=_group_order)}
               for key in GROUPS},
        }
    return out


def _wrong_text(wrong_as: dict) -> str:
    return ", ".join(f"{a} {n}" for a, n in wrong_as.items()) or "-"


def _counts(c: dict) -> str:
    return f"{c['correct']:>5} /{c['wrong']:>4} /{c['unknown']:>4}"


def table(summary: dict, actions: list[str]) -> str:
    """Per action, then per group: correct / wrong / unknown of every mode (and the
    classes its wrong ones went to)."""
    modes = [m for m in ALL_MODES if m in summary]
    head = " | ".join([f"{'action':<11}"] + [f"{m.upper() + ' ok/wrong/unk':>17}  "
                                              f"{m.upper() + ' wrong as':<30}" for m in modes])
    lines = [head, "-" * len(head)]
    for a in actions:
        cells = [summary[m]["per_action"][a] for m in modes]
        lines.append(" | ".join([f"{a:<11}"] + [f"{_counts(c):>17}  {_wrong_text(c['wrong_as']):<30}"
                                                 for c in cells]))
    lines.append("-" * len(head))
    lines.append(" | ".join([f"{'total':<11}"] + [f"{_counts(summary[m]['total']):>17}  {'':<30}"
                                                   for m in modes]))
    for key in (f"per_{g}" for g in GROUPS):
        if list(summary[modes[0]][key]) == ["None"]:   # not known for this set
            continue
        lines.append("")
        label = key.replace("per_", "by ")
        w = max(11, len(label))
        lines.append(" | ".join([f"{label:<{w}}"] + [f"{m.upper() + ' ok/wrong/unk':>17}"
                                                      for m in modes]))
        for value in summary[modes[0]][key]:
            lines.append(" | ".join([f"{value:<{w}}"] + [f"{_counts(summary[m][key][value]):>17}"
                                                          for m in modes]))
    return "\n".join(lines)


def code_description() -> str:
    """Where esec_drake comes from, and its git revision (with uncommitted edits or not)."""
    from esec_drake.cli.revision import checkout  # not in old revisions: imported here
    root = checkout()
    try:
        rev = subprocess.run(["git", "-C", root, "rev-parse", "--short", "HEAD"], check=True,
                             capture_output=True, text=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", root, "status", "--porcelain", "--", "systems",
                                "diagrams", "libraries"], check=True, capture_output=True,
                               text=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return f"{root} (not a git checkout)"
    return f"{root} at {rev}" + (" with uncommitted edits" if dirty else "")


def _run_at_commit(rev: str, argv: list[str]) -> int:
    """Extract ``rev`` of the checkout esec_drake comes from and re-run there, with that
    revision's own evaluate.py (this one imports what older packages do not have)."""
    from esec_drake.cli.revision import checkout, extracted, short  # not in old revisions
    rev = short(rev)
    with extracted(rev) as (tmp, env):
        print(f"code: {checkout()} at commit {rev} (extracted to {tmp})", flush=True)
        script = os.path.join(tmp, "tree", "tests", "recordings", "evaluate.py")
        if not os.path.isfile(script):
            script = os.path.abspath(__file__)
        return subprocess.run([sys.executable, script, *argv, "--quiet-code"],
                              env=env, cwd=tmp).returncode


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out_dir")
    parser.add_argument("--json", help="write the summary (and per-file results) here")
    parser.add_argument("--commit", help="evaluate this committed revision of the checkout "
                        "instead of the working tree")
    parser.add_argument("--library", help="library PATH (<stem>_esec.json, <stem>_sec.json "
                        "and <stem>_hmm.json, as esec study --build-library --library writes "
                        "them) instead of the default one")
    parser.add_argument("--modes", default=",".join(MODES),
                        help="comma-separated modes of esec, sec, hmm (default esec,sec)")
    parser.add_argument("--quiet-code", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.commit:
        rest = [os.path.abspath(args.out_dir)]
        if args.json:
            rest += ["--json", os.path.abspath(args.json)]
        if args.library:
            rest += ["--library", os.path.abspath(args.library)]
        if args.modes != ",".join(MODES):     # (revisions before the HMM know no --modes)
            rest += ["--modes", args.modes]
        return _run_at_commit(args.commit, rest)
    if not args.quiet_code:
        print(f"code: {code_description()}")
    paths = sorted(p for p in glob.glob(os.path.join(args.out_dir, "*.json"))
                   if not p.endswith(".clouds.json"))
    if not paths:
        print(f"error: no *.json recordings in {args.out_dir}", file=sys.stderr)
        return 2
    modes = [m.strip() for m in args.modes.split(",") if m.strip()]
    if not modes or any(m not in ALL_MODES for m in modes):
        print(f"error: --modes: expected some of {', '.join(ALL_MODES)}, got {args.modes!r}",
              file=sys.stderr)
        return 2
    try:
        libraries = load_libraries(args.library, [m for m in ALL_MODES if m in modes])
    except LibraryError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    results = evaluate(paths, libraries)
    summary = summarise(results)
    per_action = summary[next(iter(libraries))]["per_action"]
    order = [a for a in ("hide", "cut", "chop", "take_down", "put_on_top", "shake", "lay",
                         "push", "uncover", "stir") if a in per_action]
    order += sorted(set(per_action) - set(order))
    print(table(summary, order))
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"summary": summary, "results": results}, f, indent=1)
        print(f"\nwrote {args.json}")
    print()
    print(json.dumps(summary, separators=(",", ":")))
    return 0


if __name__ == "__main__":
    sys.exit(main())
