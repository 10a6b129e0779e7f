"""The paper's Figure 5 from a block-world study: the column at which each action's ESEC
becomes unique (5A) and the dendrogram of the actions' similarities (5B).

    esec figure5 [--study DIR] [--out DIR]

(also ``python -m sequences.figure5``). Reads a study's ``DIR/results.json`` (default
``out/study``, as ``esec study --out DIR`` writes it) and the chains it cached under
``DIR/chains/``, and writes ``OUT/figure5.json`` (per action: the column, counted from 1
as the paper does, at which its chain becomes unique among the study's actions, the
column the ESEC predictor decides at, its median P and the mean fraction of the action
elapsed at recognition; overall the mean fraction and P; the dendrogram's clusters at
0.5 and the class-mean dissimilarities), ``OUT/figure5a_columns.png`` and
``OUT/figure5b_dendrogram.png``, and prints them beside the paper's figures. The
similarity scale, the column count and the linkage are those of
``esec_drake.study.figure5`` (docs/design.md, "Figure 5"). A missing or bad study, a
chain missing from its cache or a bad output folder: exit status 2 and one line, before
anything is written.
"""
from __future__ import annotations

import json
import os

from esec_drake.cli.common import (
    BadInput,
    CommandParser,
    Outputs,
    out_folder,
    run_main,
    study_results,
    wrote,
)
from esec_drake.event_chain.port_types import Esec
from esec_drake.output_files import write_json
from esec_drake.study.chain_cache import chain_file, chain_folder
from esec_drake.study.figure5 import figure5, plot_figure5a, plot_figure5b

OUTPUTS = ("figure5.json", "figure5a_columns.png", "figure5b_dendrogram.png")


def parser() -> CommandParser:
    p = CommandParser("figure5", __doc__)
    p.add_argument("--study", default=os.path.join("out", "study"), metavar="DIR",
                   help="the study's folder: results.json and its chains/ (default out/study)")
    p.add_argument("--out", default=os.path.join("out", "figure5"), metavar="DIR",
                   help="the folder of figure5.json and the two figures (default out/figure5)")
    return p


def study_chains(folder: str, data: dict, path: str) -> tuple[list[dict], dict]:
    """(ESEC trials, {action: [Esec]}) of the study: each ESEC trial's chain from the
    cache its config names."""
    summary = data.get("summary") if isinstance(data.get("summary"), dict) else {}
    config = summary.get("config") if isinstance(summary.get("config"), dict) else {}
    try:
        cache = chain_folder(folder, config["perception"], float(config.get("noise_mm") or 0),
                             float(config.get("dropout") or 0))
    except (KeyError, TypeError, ValueError):
        raise BadInput(f"{path}: summary.config.perception: missing (a results.json of esec study, "
                       "not of a sweep or a shifted evaluation)") from None
    trials = [t for t in data["trials"] if isinstance(t, dict) and t.get("mode") == "esec"]
    if not trials:
        raise BadInput(f"{path}: no ESEC trials (run esec study with --modes esec,...)")
    chains: dict = {}
    for k, t in enumerate(trials):
        for key in ("action", "variant", "oracle_column", "prediction_column", "correct",
                    "t_pred", "tot", "P"):
            if key not in t:
                raise BadInput(f"{path}: ESEC trial {k}: {key}: missing")
        file = chain_file(cache, t["action"], t["variant"])
        try:
            with open(file) as f:
                chains.setdefault(t["action"], []).append(Esec.from_json(json.load(f)))
        except FileNotFoundError:
            raise BadInput(f"{file}: no such chain in the study's cache (run esec study "
                           f"--out {folder} again)") from None
        except (OSError, ValueError, KeyError, TypeError) as e:
            why = str(e).splitlines()[0] if str(e) else type(e).__name__
            raise BadInput(f"{file}: not a cached chain ({why})") from None
    if len(chains) < 2:
        raise BadInput(f"{path}: Figure 5 compares actions: the study has only "
                       f"{', '.join(chains)}")
    return trials, chains


def _percent(fraction) -> str:
    return "-" if fraction is None else f"{100 * fraction:.0f} %"


def report(data: dict) -> str:
    """Figure 5A's columns and 5B's clusters beside the paper's."""
    lines = [f"{'action':<14} {'unique at':>9} {'(range)':>8} {'predicted at':>12} "
             f"{'median P':>8} {'elapsed':>8}"]
    for action, a in sorted(data["actions"].items(),
                            key=lambda kv: (kv[1]["unique_at_column"] or 99, kv[0])):
        rng = a["unique_at_column_range"]
        lines.append(
            f"{action:<14} {a['unique_at_column'] or '-':>9} "
            f"{f'{rng[0]}-{rng[1]}' if rng else '-':>8} {a['predicted_at_column'] or '-':>12} "
            f"{'-' if a['median_P'] is None else format(a['median_P'], '.1f'):>8} "
            f"{_percent(a['mean_elapsed_fraction']):>8}")
    o, paper = data["overall"], data["paper"]
    frac = o["mean_elapsed_fraction"]
    lines.append(f"recognised after {'-' if frac is None else format(100 * frac, '.1f')} % of "
                 f"the action on average (paper {100 * paper['mean_elapsed_fraction']:.0f} %), "
                 f"mean P {'-' if o['mean_P'] is None else format(o['mean_P'], '.2f')} "
                 f"(paper {paper['mean_P']}); latest column {o['latest_unique_at_column']} "
                 f"(paper: none after {paper['latest_column']})")
    d = data["dendrogram"]
    lines.append(f"clusters at {d['threshold']:g} ({d['linkage']} linkage, {d['scale']}): "
                 + "; ".join("{" + ", ".join(c) + "}" for c in d["clusters"]))
    return "\n".join(lines)


def run(args) -> dict:
    out_folder(args.out)
    path, data = study_results(args.study)
    outputs = Outputs([path])
    for name in OUTPUTS:
        outputs.add(os.path.join(args.out, name), "--out")
    trials, chains = study_chains(args.study, data, path)
    result = figure5(trials, chains)
    result["study"] = os.path.abspath(args.study)
    print(report(result))
    files = [os.path.join(args.out, n) for n in OUTPUTS]
    write_json(files[0], result)
    plot_figure5a(result, files[1])
    plot_figure5b(result, files[2])
    for file, what in zip(files, ("the columns, P and clusters", "Figure 5A", "Figure 5B")):
        wrote(file, what)
    return result


def figure5_command(args) -> int:
    run(args)
    return 0


def main(argv=None) -> int:
    return run_main(parser(), figure5_command, argv)


if __name__ == "__main__":
    raise SystemExit(main())
