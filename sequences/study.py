"""The block-world study (the paper's VR study, re-created): how early is an action known?

    esec study [--variants 30] [--train 100] [--seed S]
               [--perception camera|oracle] [--noise-mm SIGMA] [--dropout F]
               [--actions a,b,...] [--jobs 2 | --scheduler local[:N]|ADDRESS] [--out DIR]
               [--library PATH] [--build-library] [--alignment warped|columns]
               [--ratio R] [--modes esec,sec[,hmm]] [--sweep] [--shifted]

(also ``python -m sequences.study``).

Simulations run in a pool of ``--jobs`` processes on this machine, or with
``--scheduler`` as Dask tasks: ``local:N`` starts a LocalCluster of N workers here, an
address (``tcp://host:8786``) uses a running scheduler and its workers on other machines
(docs/cluster.md). The results are the same either way; this process writes the chain
cache and the results, so workers need the package but no shared folder. A scheduler
that cannot be reached: exit status 2 and one line, before anything is simulated.

Every action of ``esec_drake.block_world.actions.ACTIONS`` (the paper's ten; or the
``--actions`` given; ``--actions all``: the 35 of the paper's Figure 5,
``block_world.figure5_actions``, with ``libraries/figure5*.json`` by default) is
simulated in ``--variants`` evaluation variants, ids ``seed * 100000 + 0 .. N-1``, and
each chain is predicted in every mode of ``--modes``: against the template libraries
(``esec`` and ``sec``, the default) and, with ``hmm``, by the HMM baseline
(``esec_drake.prediction.hmm_core``: one hidden Markov model per class over the
per-frame relation states).

Libraries: ``--library PATH`` names one file per mode, ``<stem>_esec.json``,
``<stem>_sec.json`` (``esec-library/1``) and ``<stem>_hmm.json`` (``esec-hmm/1``), where
the stem is PATH without ``.json`` (and without a trailing ``_esec`` / ``_sec`` /
``_hmm``); a directory PATH stands for ``PATH/block_world.json``. The default PATH is the
committed ``libraries/block_world.json``, i.e. ``libraries/block_world_esec.json``,
``_sec.json`` and ``_hmm.json``. ``--build-library`` first simulates the training
variants (ids ``50000 + seed * 100000 + 0 .. T-1``, never evaluated) with the geometry
oracle, builds the library of every mode of ``--modes`` (``predictor_core.calibrate``,
every training chain a template, ``--alignment`` and ``--ratio`` as given;
``hmm_core.train`` for the HMM) and writes them there.

Chains are cached as ``esec/1`` JSON under
``DIR/chains/<perception>-s<sigma mm>-d<dropout>/<action>-<variant>.json`` and re-used
when present and made from the same inputs: each file carries ``cache_key``, the chain's
scenario exactly as simulated (action, variant, perception, camera, depth noise and its
seed, relation parameters), Drake's version and ``CHAIN_FORMAT_VERSION``
(``esec_drake.study.chain_cache``); a file with another key, or one that is not a
plausible chain, is simulated again. A library records the key of its training chains
(without action, variant and noise seed), and evaluating with a library made from other
inputs prints a warning. The camera's depth noise of a trial is seeded with
``crc32("<action>/<variant>")``, the same for every noise level (common random numbers
across the sweep).

Per trial and mode: ``t_pred`` = time of the deciding column minus the time of the chain's
first column (the hand's first appearance); ``P = (1 - t_pred / tot) * 100`` for a correct
prediction, null otherwise; ``oracle_column`` = the earliest column where the trial's
chain prefix is unique among all evaluated chains of the other actions
(``predictor_core.oracle_columns``; SEC chains in SEC mode). A wrong or missing
prediction is an error: it stays in every accuracy denominator.

Writes ``DIR/results.json`` (trials and summary), prints a per-action table and plots
``DIR/figure3a_P.png``, ``DIR/figure1d_times.png`` and ``DIR/confusion_<mode>.png`` for
every mode. ``--sweep`` instead runs the camera at sigma = 0, 1, 2, 4 mm
and at 2 mm with 5 % pixel dropout and writes ``DIR/sweep.json`` with a table of accuracy
and median P per mode.

``--shifted`` asks whether the calibrated predictor holds on demonstrators with other
timings: it builds libraries from training variants in the block world's "train" timing
regime (pauses 0.2-1.0 s, phase speeds 0.8-1.2x) into ``DIR/library_train/``, then
evaluates them on evaluation variants in that regime (in range) and in the "shifted"
one (pauses 0.05-0.2 s or 1.0-2.0 s, speeds 0.6-0.8x or 1.2-1.5x), and writes
``DIR/shifted.json`` with both and a table of accuracy, wrong and unknown shares, P and
the oracle gap. ``--perception`` is the evaluation's (default camera, as in every
command; ``oracle`` for the paper's exact geometry, the VR study's); the libraries are
always built with the oracle. Bad options, libraries or output folder: exit status 2
and one line on stderr, before anything is simulated; a simulation that fails: exit
status 1 (esec_drake.cli.common).
"""
from __future__ import annotations

import math
import os
import time

from esec_drake.cli.common import (
    EXIT_UNFINISHED,
    BadInput,
    CommandParser,
    Outputs,
    add_perception,
    log,
    out_folder,
    run_main,
    wrote,
)
from esec_drake.output_files import write_json
from esec_drake.prediction.library import (
    ALL_MODES,
    DEFAULT_LIBRARY,
    FIGURE5_LIBRARY,
    LibraryError,
    library_paths,
    load_library,
    save_library,
)
from esec_drake.prediction.predictor_core import ALIGNMENTS, MODES
from esec_drake.study.chain_cache import ChainSource, StudyFailed, key_differences
from esec_drake.study.metrics import evaluate, summarise
from esec_drake.study.plots import plot_names, write_plots
from esec_drake.study.reports import format_shifted, format_sweep, format_table, table1_text
from esec_drake.study.variants import (
    all_actions,
    available_actions,
    default_actions,
    eval_variants,
    train_variants,
)

# The libraries' prediction rule (docs/design.md section "Prediction"): every training
# chain is a template; a class is as similar as its NEIGHBOURS most similar templates
# (the block world's demonstrators grip from the side or from above, carry high or
# low); calibration lets a wrong prediction cost ERROR_COST unknown ones; a chain's
# columns meet a template's along their best alignment (ALIGNMENT, "warped"; the paper's
# column-by-column comparison is --alignment columns); a leader far from every template
# needs a lead in proportion (RATIO, the distance-ratio test; 1 is the gap alone).
NEIGHBOURS = 2
ERROR_COST = 8.0
ALIGNMENT = "warped"
RATIO = 1.5
# Variants per action at most: every chain and its trials are held in memory (and 1000
# of ten actions are hours of simulation); below the variant numbering's TRAIN_OFFSET.
MAX_VARIANTS = 1000
MAX_JOBS = 64   # simulation processes
SWEEP = ((0.0, 0.0), (1.0, 0.0), (2.0, 0.0), (4.0, 0.0), (2.0, 0.05))  # (sigma mm, dropout)
def parser() -> CommandParser:
    p = CommandParser("study", __doc__)
    p.add_argument("--variants", type=int, default=30,
                   help=f"evaluation variants per action, 1..{MAX_VARIANTS} (ids seed*100000 "
                   "+ 0..N-1; default 30)")
    p.add_argument("--train", type=int, default=100,
                   help=f"training variants per action for --build-library, 1..{MAX_VARIANTS}, "
                        "every one a template (ids 50000 + seed*100000 + 0..N-1; default 100)")
    p.add_argument("--seed", type=int, default=0, help="variant and template seed (default 0)")
    add_perception(p)
    p.add_argument("--noise-mm", type=float, default=0.0,
                   help="camera depth noise sigma, mm, >= 0 (default 0)")
    p.add_argument("--dropout", type=float, default=0.0,
                   help="camera pixel dropout fraction, in [0, 1) (default 0)")
    p.add_argument("--actions", help="comma-separated actions, or all (the 35 of the "
                   "paper's Figure 5, with the libraries libraries/figure5*.json unless "
                   "--library is given); default: the ten of the block-world study, "
                   f"{', '.join(default_actions())}")
    p.add_argument("--jobs", type=int, default=2, help="simulation processes, 1..64 (default 2)")
    p.add_argument("--scheduler", metavar="local[:N]|ADDRESS",
                   help="run the simulations on Dask: local:N starts N worker processes "
                        "here (local: one per core), ADDRESS (tcp://host:8786) connects to "
                        "a running scheduler; instead of --jobs' pool (--jobs is then unused)")
    p.add_argument("--out", default=os.path.join("out", "study"), metavar="DIR",
                   help="the folder of results.json, the plots and the chain cache "
                   "(default out/study)")
    p.add_argument("--library", default=DEFAULT_LIBRARY,
                   help="library PATH: <stem>_esec.json and <stem>_sec.json "
                        "(default libraries/block_world.json)")
    p.add_argument("--build-library", action="store_true",
                   help="simulate the training variants (oracle), calibrate and write the "
                        "libraries to --library, then evaluate")
    p.add_argument("--sweep", action="store_true",
                   help="camera noise sweep (sigma 0,1,2,4 mm; 2 mm + 5%% dropout) -> "
                        "sweep.json, instead of the single study (ignores --perception, "
                        "--noise-mm, --dropout)")
    p.add_argument("--alignment", choices=ALIGNMENTS, default=ALIGNMENT,
                   help="how --build-library and --shifted libraries compare a chain's "
                        f"columns with a template's: {ALIGNMENT} (default: along their best "
                        "alignment) or columns (column k with column k, the paper's)")
    p.add_argument("--ratio", type=float, default=RATIO,
                   help="the libraries' distance ratio: every other class at least this "
                        "many times as far from 100 %% similar as the leading class, plus "
                        f"the calibrated gap (default {RATIO:g}; 1: the gap alone)")
    p.add_argument("--modes", default=",".join(MODES), metavar="esec,sec[,hmm]",
                   help="how the chains are predicted, comma-separated: esec and sec (the "
                        "template libraries), hmm (the HMM baseline); default esec,sec")
    p.add_argument("--shifted", action="store_true",
                   help="timing-shifted evaluation: libraries from 'train' timing variants, "
                        "evaluated in range and on 'shifted' timings -> shifted.json")
    return p


def check_args(args) -> list[str]:
    """Validate the options; returns the actions to study."""
    known = available_actions()
    if args.actions is None:
        actions = default_actions()
    elif args.actions.strip() == "all":
        actions = all_actions()
    else:
        actions = [a.strip() for a in args.actions.split(",") if a.strip()]
        if not actions:
            raise BadInput("--actions: give at least one action")
        bad = [a for a in actions if a not in known]
        if bad:
            raise BadInput(f"--actions: unknown action {bad[0]!r}; valid: {', '.join(known)}")
        actions = list(dict.fromkeys(actions))
    if args.library == DEFAULT_LIBRARY and not set(actions) <= set(default_actions()):
        args.library = FIGURE5_LIBRARY    # the 35 actions' libraries, beside the ten's
    if not 1 <= args.variants <= MAX_VARIANTS:
        raise BadInput(f"--variants must be in 1..{MAX_VARIANTS}, got {args.variants}")
    if not 1 <= args.train <= MAX_VARIANTS:
        raise BadInput(f"--train must be in 1..{MAX_VARIANTS}, got {args.train}")
    if args.seed < 0:
        raise BadInput(f"--seed must be >= 0, got {args.seed}")
    if not (math.isfinite(args.noise_mm) and args.noise_mm >= 0):
        raise BadInput(f"--noise-mm must be >= 0, got {args.noise_mm}")
    if not (0.0 <= args.dropout < 1.0):
        raise BadInput(f"--dropout must be in [0, 1), got {args.dropout}")
    if args.perception == "oracle" and (args.noise_mm or args.dropout) and not args.sweep:
        raise BadInput("--noise-mm/--dropout act on the camera: add --perception camera")
    if not (math.isfinite(args.ratio) and args.ratio >= 1):
        raise BadInput(f"--ratio must be >= 1, got {args.ratio}")
    if args.jobs < 1:
        raise BadInput(f"--jobs must be >= 1, got {args.jobs}")
    if args.shifted and (args.sweep or args.build_library):
        raise BadInput("--shifted builds its own libraries and runs one perception: "
                       "not with --sweep or --build-library")
    if args.scheduler is not None:
        from esec_drake.study.cluster import SchedulerError, parse_scheduler
        try:
            parse_scheduler(args.scheduler)
        except SchedulerError as e:
            raise BadInput(f"--scheduler: {e}") from None
    modes = [m.strip() for m in str(args.modes).split(",") if m.strip()]
    bad = [m for m in modes if m not in ALL_MODES]
    if not modes or bad:
        raise BadInput(f"--modes: {'unknown mode ' + repr(bad[0]) if bad else 'give at least one'}"
                       f"; valid: {', '.join(ALL_MODES)}")
    args.modes = [m for m in ALL_MODES if m in modes]
    out_folder(args.out)
    if args.jobs > MAX_JOBS:
        raise BadInput(f"--jobs must be in 1..{MAX_JOBS}, got {args.jobs}")
    chains = os.path.join(args.out, "chains")
    if os.path.exists(chains) and not os.path.isdir(chains):
        raise BadInput(f"--out: {chains} (the chain cache) is not a directory")
    outputs = Outputs()
    for name in ("results.json", "sweep.json", "shifted.json", *plot_names(args.modes)):
        outputs.add(os.path.join(args.out, name), "--out")
    if args.build_library:
        for path in library_paths(args.library, args.modes).values():
            outputs.add(path, "--library")
    return actions


def build_libraries(source: ChainSource, args, actions: list[str]) -> dict:
    """Simulate the training variants with the oracle, build the library of every mode,
    write them."""
    from esec_drake.prediction.hmm_core import FOLDS, train
    from esec_drake.prediction.predictor_core import calibrate
    variants = train_variants(args.seed, args.train)
    chains = source.chains(actions, variants, "oracle", label="training (oracle)")
    meta = {"built_by": "esec study --build-library",
            "perception": "oracle", "actions": actions, "seed": args.seed,
            "train_variants": [variants[0], variants[-1]], "train_per_class": args.train,
            "chain_key": source.library_key()}
    libraries, files = {}, library_paths(args.library, args.modes)
    for mode in args.modes:
        start = time.perf_counter()
        if mode == "hmm":
            log.info("HMM: fitting %d x %d models for the calibration, then %d (about a "
                     "minute per 500 training chains)", FOLDS, len(chains), len(chains))
            lib = train(chains, args.seed, meta, error_cost=ERROR_COST)
            rule = f"margin {lib.margin:.3g} nats"
        else:
            lib = calibrate(chains, mode, args.train, args.seed, meta, neighbours=NEIGHBOURS,
                            error_cost=ERROR_COST, alignment=args.alignment, ratio=args.ratio)
            rule = f"({args.alignment}, ratio {args.ratio:g}): high {lib.high:g}, gap {lib.gap:g}"
        libraries[mode] = lib
        save_library(lib, files[mode])
        cal = lib.meta.get("calibration", {})
        print(f"{mode.upper()} library {rule}, {cal.get('errors', '?')} training errors, "
              f"{cal.get('unknown', '?')} unknown ({time.perf_counter() - start:.1f} s) "
              f"-> {files[mode]}")
    return libraries


def warn_other_inputs(libraries: dict, files: dict, current: dict) -> None:
    """One warning on stderr if a library's training chains were made from other inputs
    than chains made now (its meta's ``chain_key`` against ``current``)."""
    differ = {}
    for mode, lib in libraries.items():
        recorded = lib.meta.get("chain_key")
        differ[mode] = (["no chain_key recorded"] if recorded is None
                        else key_differences(recorded, current))
    bad = [m for m in libraries if differ.get(m)]
    if not bad:
        return
    shown = differ[bad[0]][:3] + (["..."] if len(differ[bad[0]]) > 3 else [])
    log.warning("warning: %s %s built from chains of other inputs (%s); rebuild with "
                "--build-library", " and ".join(files[m] for m in bad),
                "were" if len(bad) > 1 else "was", "; ".join(shown))


def get_libraries(source: ChainSource, args, actions: list[str]) -> dict:
    if args.build_library:
        return build_libraries(source, args, actions)
    libraries = {mode: load_library(args.library, mode) for mode in args.modes}
    files = library_paths(args.library, args.modes)
    for mode, lib in libraries.items():
        missing = [a for a in actions if a not in lib.classes]
        if missing:
            raise BadInput(
                f"{files[mode]}: no class {missing[0]!r} (classes: "
                f"{', '.join(lib.classes)}); rebuild it with --build-library")
    warn_other_inputs(libraries, files, source.library_key())
    return libraries


def _config(args, actions, libraries, perception, sigma_mm, dropout) -> dict:
    variants = eval_variants(args.seed, args.variants)
    return {"actions": actions, "variants": args.variants,
            "variant_ids": [variants[0], variants[-1]], "seed": args.seed,
            "perception": perception, "noise_mm": sigma_mm, "dropout": dropout,
            "modes": list(libraries),
            "library": library_paths(args.library, list(libraries)),
            "thresholds": {m: _thresholds(lib) for m, lib in libraries.items()},
            "library_classes": list(next(iter(libraries.values())).classes)}


def _thresholds(library) -> dict:
    if library.mode == "hmm":
        return {"margin": library.margin}
    return {"high": library.high, "low": library.low, "gap": library.gap,
            "ratio": library.ratio, "alignment": library.alignment}


def score(chains, variants, actions, libraries):
    """The trials of ``chains`` against the libraries, and their summary."""
    trials = evaluate(chains, variants, libraries)
    return trials, summarise(trials, actions, {m: lib.classes for m, lib in libraries.items()})


def run_study(source, args, actions, libraries, perception, sigma_mm, dropout, label=""):
    variants = eval_variants(args.seed, args.variants)
    chains = source.chains(actions, variants, perception, sigma_mm, dropout, label)
    return score(chains, variants, actions, libraries)


def run(args) -> dict:
    actions = check_args(args)
    if args.shifted:
        return run_shifted(args, actions)
    started = time.perf_counter()
    with chain_source(args, args.out) as source:
        libraries = get_libraries(source, args, actions)
        if args.sweep:
            return run_sweep(source, args, actions, libraries, started)
        trials, summary = run_study(source, args, actions, libraries, args.perception,
                                    args.noise_mm, args.dropout)
    summary["chains"] = source.log
    summary["config"] = _config(args, actions, libraries, args.perception, args.noise_mm,
                                args.dropout)
    summary["wall_time_s"] = round(time.perf_counter() - started, 2)
    results = {"format": "esec-study/1", "trials": trials, "summary": summary}
    path = os.path.join(args.out, "results.json")
    write_json(path, results)
    noise = (f", sigma {args.noise_mm:g} mm, dropout {args.dropout:g}"
             if args.perception == "camera" else "")
    print(f"\n{len(actions)} actions x {args.variants} variants, {args.perception}{noise}; "
          f"P and columns are medians (columns 0-based)")
    print(format_table(summary))
    table1 = table1_text(summary)
    if table1:
        print()
        print(table1)
    for p in write_plots(trials, summary, args.out):
        wrote(p, "a figure")
    wrote(path, f"the trials and the summary ({summary['wall_time_s']:.1f} s)")
    return results


def chain_source(args, out: str, **overrides) -> ChainSource:
    """The study's ChainSource: the pool of --jobs, or --scheduler's Dask cluster (a
    scheduler that cannot be reached is bad input: found before any simulation)."""
    from esec_drake.study.cluster import SchedulerError
    try:
        return ChainSource(out, args.jobs, args.scheduler, **overrides)
    except SchedulerError as e:
        raise BadInput(f"--scheduler: {e}") from None


def run_sweep(source, args, actions, libraries, started) -> dict:
    """Every level of the sweep as one computation (one progress bar for its whole
    grid), then each level evaluated."""
    variants = eval_variants(args.seed, args.variants)
    grids = source.chains_many([(actions, variants, "camera", sigma_mm, dropout)
                                for sigma_mm, dropout in SWEEP], label="camera sweep")
    levels = []
    for (sigma_mm, dropout), chains in zip(SWEEP, grids):
        trials, summary = score(chains, variants, actions, libraries)
        levels.append({"sigma_mm": sigma_mm, "dropout": dropout,
                       "overall": summary["overall"], "per_action": summary["per_action"],
                       "confusion": summary["confusion"], "trials": trials})
    config = _config(args, actions, libraries, "camera", None, None)
    data = {"format": "esec-sweep/1", "config": config, "levels": levels, "chains": source.log,
            "wall_time_s": round(time.perf_counter() - started, 2)}
    path = os.path.join(args.out, "sweep.json")
    write_json(path, data)
    print()
    print(format_sweep(levels))
    wrote(path, f"the noise sweep ({data['wall_time_s']:.1f} s)")
    return data


def run_shifted(args, actions) -> dict:
    """Libraries from the 'train' timing regime, evaluated in range and shifted."""
    started = time.perf_counter()
    args.library = os.path.join(args.out, "library_train", "block_world.json")
    regimes, logs = {}, []
    with chain_source(args, os.path.join(args.out, "train"), timing="train") as source:
        libraries = build_libraries(source, args, actions)
        regimes["in range (train)"] = run_study(source, args, actions, libraries,
                                                args.perception, args.noise_mm, args.dropout,
                                                "evaluation, train timing")
        logs += source.log
    with chain_source(args, os.path.join(args.out, "shifted"), timing="shifted") as source:
        regimes["shifted"] = run_study(source, args, actions, libraries, args.perception,
                                       args.noise_mm, args.dropout, "evaluation, shifted timing")
        logs += source.log
    summaries = {name: summary for name, (_, summary) in regimes.items()}
    data = {"format": "esec-shifted/1",
            "config": _config(args, actions, libraries, args.perception, args.noise_mm,
                              args.dropout),
            "regimes": {name: {"timing": "train" if name.startswith("in range") else "shifted",
                               "trials": trials, "summary": summary}
                        for name, (trials, summary) in regimes.items()},
            "chains": logs, "wall_time_s": round(time.perf_counter() - started, 2)}
    path = os.path.join(args.out, "shifted.json")
    write_json(path, data)
    print()
    for name, summary in summaries.items():
        print(f"{name}:")
        print(format_table(summary))
        print()
    print(format_shifted(summaries))
    wrote(path, f"the timing-shifted evaluation ({data['wall_time_s']:.1f} s)")
    return data


def main(argv=None) -> int:
    return run_main(parser(), study, argv)


def study(args) -> int:
    try:
        run(args)
    except LibraryError as e:
        raise BadInput(str(e)) from None
    except StudyFailed as e:
        log.error("%s", e)
        return EXIT_UNFINISHED
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
