"""Golden chains: every block-world action's oracle chain (variant 0, the scene's default
oracle front-end) is simulated and compared with the committed ``golden/<action>.json``
(esec/1 with the ``chain_format`` and Drake version it was made with): roles, pairs,
cells and frames exactly, column times and ``tot`` to 1e-6 s.

The study's chain cache is keyed on a chain's inputs and on
``esec_drake.study.chain_cache.CHAIN_FORMAT_VERSION``, not on the source: these tests are
what notices that code changed the chains. When they fail:

- the change is a regression: fix the code;
- the change is meant: bump ``CHAIN_FORMAT_VERSION`` (every cached chain is then simulated
  again), regenerate the golden chains with

      .venv/bin/python tests/block_world/test_golden_chains.py [ACTION ...]

  and rebuild the libraries (``esec study --build-library``), in one commit.

A new action fails ``test_every_action_has_a_golden_chain`` until its chain is generated the
same way. The oracle scenes take about a second each.
"""
import json
import math
import re
import sys
from pathlib import Path

import pytest

from esec_drake.block_world.actions import ACTIONS
from esec_drake.diagrams.block_world import simulate_scene
from esec_drake.study.chain_cache import CHAIN_FORMAT_VERSION, drake_version

GOLDEN = Path(__file__).parent / "golden"
REGENERATE = "python tests/block_world/test_golden_chains.py"
HOW = (f"if the change of the chain is meant, bump CHAIN_FORMAT_VERSION in "
       f"systems/study/chain_cache.py (now {CHAIN_FORMAT_VERSION}), regenerate with "
       f"`{REGENERATE}` and rebuild the libraries; otherwise it is a regression")
TIME_TOLERANCE = 1e-6


def golden_chain(action: str) -> dict:
    """The chain the golden file of ``action`` holds, simulated now."""
    run = simulate_scene(action, 0, "oracle")
    return {**run.esec.to_json(), "chain_format": CHAIN_FORMAT_VERSION, "drake": drake_version()}


def chain_differences(golden: dict, now: dict) -> list[str]:
    """Where ``now`` differs from ``golden``: roles, pairs, column count, per column its
    frame and cells exactly and its time to TIME_TOLERANCE, and tot."""
    out = [f"{field}: {golden.get(field)!r} -> {now.get(field)!r}"
           for field in ("format", "pairs", "roles") if golden.get(field) != now.get(field)]
    g, n = golden["columns"], now["columns"]
    if len(g) != len(n):
        out.append(f"columns: {len(g)} -> {len(n)}")
    for k, (a, b) in enumerate(zip(g, n)):
        for field in ("frame", "tn", "ssr", "dsr"):
            if a[field] != b[field]:
                out.append(f"column {k} {field}: {a[field]} -> {b[field]}")
        if abs(a["t"] - b["t"]) > TIME_TOLERANCE:
            out.append(f"column {k} t: {a['t']} -> {b['t']}")
    tg, tn = golden["tot"], now["tot"]
    if (tg is None) != (tn is None) or (tg is not None and not math.isclose(
            tg, tn, rel_tol=0.0, abs_tol=TIME_TOLERANCE)):
        out.append(f"tot: {tg} -> {tn}")
    return out


def read_golden(action: str) -> dict:
    path = GOLDEN / f"{action}.json"
    if not path.is_file():
        pytest.fail(f"{path}: no golden chain; make it with `{REGENERATE} {action}`")
    return json.loads(path.read_text())


def test_every_action_has_a_golden_chain():
    files = sorted(p.stem for p in GOLDEN.glob("*.json"))
    missing = sorted(set(ACTIONS) - set(files))
    assert not missing, f"no golden chain for {missing}: `{REGENERATE} {' '.join(missing)}`"
    assert not set(files) - set(ACTIONS), f"golden chains of no action: {set(files) - set(ACTIONS)}"


@pytest.mark.parametrize("action", sorted(ACTIONS))
def test_oracle_chain_is_the_golden_one(action):
    golden = read_golden(action)
    assert golden.get("chain_format") == CHAIN_FORMAT_VERSION, (
        f"golden/{action}.json was made with chain format {golden.get('chain_format')}, the "
        f"code is at {CHAIN_FORMAT_VERSION}: regenerate with `{REGENERATE}`")
    differences = chain_differences(golden, golden_chain(action))
    assert not differences, (f"the {action} oracle chain (variant 0) is not the golden one:\n  "
                             + "\n  ".join(differences[:12]) + f"\n{HOW}")


def test_the_comparison_sees_a_change():
    golden = read_golden("hide")
    moved = json.loads(json.dumps(golden))
    moved["columns"][1]["t"] += 2 * TIME_TOLERANCE
    moved["columns"][2]["dsr"][0] = "Q"
    assert chain_differences(golden, moved) == [
        f"column 1 t: {golden['columns'][1]['t']} -> {moved['columns'][1]['t']}",
        f"column 2 dsr: {golden['columns'][2]['dsr']} -> {moved['columns'][2]['dsr']}"]
    rounded = json.loads(json.dumps(golden))
    rounded["columns"][1]["t"] += TIME_TOLERANCE / 2
    assert chain_differences(golden, rounded) == []


def golden_text(doc: dict) -> str:
    """JSON with every list of cells on one line: a changed cell shows in a diff beside
    the rest of its sub-table row."""
    text = json.dumps(doc, indent=1, allow_nan=False)
    return re.sub(r"\[\s*\n\s*([^\[\]{}]*?)\s*\n\s*\]",
                  lambda m: "[" + re.sub(r",\s*\n\s*", ", ", m.group(1)) + "]", text) + "\n"


def regenerate(actions) -> None:
    """Write the golden chain of each of ``actions`` (all when empty)."""
    from esec_drake.output_files import write_text
    for action in actions or sorted(ACTIONS):
        if action not in ACTIONS:
            raise SystemExit(f"error: unknown action {action!r}; valid: {', '.join(sorted(ACTIONS))}")
        write_text(str(GOLDEN / f"{action}.json"), golden_text(golden_chain(action)))
        print(f"wrote {GOLDEN / f'{action}.json'}")


if __name__ == "__main__":
    regenerate(sys.argv[1:])
