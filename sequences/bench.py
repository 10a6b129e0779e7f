"""Benchmarks, measured side by side in one run (`make bench`).

(a) Relations + EsecAccumulator replaying an 8-object tracks file, in a Simulator.
(b) The camera pipeline of the block-world hide: render depth + labels (VTK, EGL),
    segment, boxes, relations and chain, at 320x240 and 640x480; the oracle front-end
    (no rendering) for comparison.

(d) One Predictor update (a new column compared with a 200-template library; target
    <= 1 ms).
(c) The chaining statistics: 10000 draws x 120 orders = 1.2 million cases, drawn from
    Table 1 and evaluated with the game's timing rule (target <= 2 s).
(e) The robot cell: one arm performs take_down (config 1) while the camera pipeline
    (320x240 at 30 Hz, perception, relations, accumulator, predictor) watches it and the
    other arm holds still; the real-time factor of the whole action, planning included
    (target >= 3), beside the same action with the oracle front-end (e').
(f) The full loop: the robots' game, sequence 1 in ESEC mode, start to end (two arms,
    the camera at 30 Hz with one perception for both hands, five chains and predictors,
    the Sequencer); its real-time factor (target >= 2), beside the same game with the
    geometry oracle (f'), so that the share of perception stays visible.
    (e)-(f'): the median of ``--repeats`` runs.

(g) Only with ``--study-baseline REV``, and then alone: the oracle study (300 trials,
    ``esec study --perception oracle`` from an empty chain cache, with the libraries each
    revision ships) at REV and at this code, alternately, ``--repeats`` times each; the
    median wall seconds of each and their ratio (target: this code within 1.5x of the
    baseline's). REV is extracted with ``git archive`` (``esec_drake.cli.revision``).

(i) Only with ``--cluster``, and then alone: the 300-trial oracle study from an empty
    chain cache in the process pool (``--jobs 2``, ``--jobs 1``) and on Dask LocalClusters
    of 2 and 1 workers (``--scheduler local:2``, ``local:1``), alternately (the order
    reversed every other repeat), ``--repeats`` times each: the median wall seconds and
    those of the simulation phase (results.json), each run's, and the medians of each
    repeat's ratios: local:2 against the pool (target <= 1.1), and the speed-ups of 2
    workers over 1, of Dask (target >= 1.8) and of the pool beside it (what this
    machine's two cores give).

(h) Only with ``--human-study``, and then alone: the human experiment's page in headless
    Chromium against a server of the full pool (300 + 10 stimuli, made into
    out/human_study/stimuli if missing: minutes, once): from opening the address to the
    consent page, to the first trial ready, and to its first frame drawn (target: within
    2 s), and between an answer and the next scene's first frame; a fresh browser
    profile per repeat. Beside them, the stimuli's sizes (target: a few MB at most).

(j) Only with ``--rasterizer-threads``, and then alone: rows (b) at 320x240, (e) and (f),
    each in a fresh process, with Mesa's rasterizer threads as this code sets them
    (``LP_NUM_THREADS=0``: rasterized in the rendering thread) and as Mesa's default
    (one per core), alternately (the order reversed every other repeat), ``--repeats``
    times each: the medians and the median of each repeat's ratio.

Figures (a)-(b) are frames per second of simulated 30 fps camera frames, the median of
``--repeats`` runs, and as a multiple of the 30 fps camera rate (>= 1 is real time).
The machine is noisy: compare ratios within one run, not absolute numbers across runs.
A bad option: exit status 2 and one line; a baseline study that fails: exit status 1
(esec_drake.cli.common).
"""
from __future__ import annotations

import copy
import statistics
import sys
import time

import numpy as np

from esec_drake.cli.common import EXIT_UNFINISHED, BadInput, CommandParser, in_range, log, run_main

CAMERA_RATE = 30.0


def eight_object_tracks():
    """The hide choreography plus three more distractor blocks: 8 objects, 30 fps."""
    from esec_drake.block_world.actions import hide
    from esec_drake.perception.tracks_file import tracks_from_arrays
    act = hide(0)
    times = np.arange(int(act.duration * CAMERA_RATE) + 1) / CAMERA_RATE
    boxes = np.stack([act.choreography.boxes(act.names, t) for t in times])
    extra = np.array([[-0.25 + 0.06 * j, 0.18, 0.0, -0.21 + 0.06 * j, 0.22, 0.05] for j in range(3)])
    boxes = np.concatenate([boxes, np.repeat(extra[None], len(times), axis=0)], axis=1)
    names = act.names + ("extra_1", "extra_2", "extra_3")
    kinds = act.kinds + ("object",) * 3
    return tracks_from_arrays(names, kinds, times, boxes)


def bench_tracks(repeats: int) -> dict:
    from esec_drake.diagrams.esec_pipeline import encode_tracks
    tracks = eight_object_tracks()
    rates = []
    for _ in range(repeats):
        start = time.perf_counter()
        encode_tracks(tracks)
        rates.append(len(tracks.times) / (time.perf_counter() - start))
    return {"what": "(a) tracks replay, 8 objects: relations + accumulator",
            "fps": statistics.median(rates)}


def bench_scene(perception: str, width: int, height: int, seconds: float, repeats: int) -> dict:
    from pydrake.systems.analysis import Simulator

    from esec_drake.diagrams.block_world import SCENARIO, build_block_world, load_scenario
    scenario = load_scenario(SCENARIO, perception=perception)
    camera = copy.copy(scenario.camera)
    camera.width, camera.height = width, height
    scenario.camera = camera
    rates = []
    for _ in range(repeats):
        world = build_block_world(scenario)
        simulator = Simulator(world.diagram)
        simulator.Initialize()
        simulator.AdvanceTo(0.5)   # warm-up: renderer start, caches
        start = time.perf_counter()
        simulator.AdvanceTo(0.5 + seconds)
        rates.append(seconds * CAMERA_RATE / (time.perf_counter() - start))
    label = f"(b) camera pipeline {width}x{height}" if perception == "camera" else \
        "(b') oracle front-end (no rendering)"
    return {"what": label, "fps": statistics.median(rates)}


def bench_chain(repeats: int) -> float:
    """Median seconds for 1.2 million chaining cases (draws + evaluation, no plots)."""
    from esec_drake.cli.chain import draw_table1, evaluate
    runs = []
    for seed in range(repeats):
        start = time.perf_counter()
        evaluate(draw_table1(10000, np.random.default_rng(seed)))
        runs.append(time.perf_counter() - start)
    return statistics.median(runs)


def bench_robot_cell(perception: str, repeats: int) -> dict:
    """Median real-time factor of one robot action in the full robot-cell Diagram."""
    import dataclasses

    from esec_drake.diagrams.robot_cell import load_scenario, simulate_action
    scenario = dataclasses.replace(load_scenario(), perception=perception)
    runs = [simulate_action(scenario, "1", "left", "take_down") for _ in range(repeats)]
    label = ("(e) robot cell, one arm + camera pipeline 320x240" if perception == "camera"
             else "(e') robot cell, one arm + oracle front-end")
    return {"what": label, "rtf": statistics.median(r.rtf for r in runs),
            "ok": all(r.success for r in runs)}


def bench_game(repeats: int, perception: str = "camera", sequence: str = "sequence1.yaml",
               mode: str = "esec") -> dict:
    """Median real-time factor of a whole game in one Diagram."""
    import os

    from esec_drake.diagrams.robot_game import load_sequence, simulate_game
    from esec_drake.resources import scene_file
    runs = [simulate_game(load_sequence(scene_file(sequence), mode=mode), perception=perception)
            for _ in range(repeats)]
    label = (f"(f) full loop: {os.path.basename(sequence)}, {mode}, two arms + camera"
             if perception == "camera" else "(f') the same game with the geometry oracle")
    return {"what": label, "rtf": statistics.median(r.rtf for r in runs),
            "ok": all(r.report.finished and r.fault is None for r in runs)}


def bench_study(baseline: str, repeats: int) -> dict:
    """Median wall seconds of the 300-trial oracle study at ``baseline`` and at this code,
    run alternately (each in a fresh process and an empty output folder)."""
    import os
    import subprocess
    import tempfile

    from esec_drake.cli.revision import extracted, short
    rev = short(baseline)
    seconds = {rev: [], "this code": []}
    command = [sys.executable, "-m", "esec_drake.cli.study", "--perception", "oracle"]
    with extracted(rev) as (old, old_env), tempfile.TemporaryDirectory(prefix="esec_bench_") as tmp:
        for k in range(repeats):
            for label, env in ((rev, old_env), ("this code", dict(os.environ))):
                out = os.path.join(tmp, f"{len(seconds[label])}-{label.replace(' ', '_')}")
                print(f"(g) study {k + 1}/{repeats} at {label} ...", flush=True)
                start = time.perf_counter()
                # its progress bar would interleave with these lines: kept, shown on failure
                run = subprocess.run(command + ["--out", out], env=env, cwd=tmp,
                                     stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
                seconds[label].append(time.perf_counter() - start)
                if run.returncode:
                    raise RuntimeError(f"the study at {label} failed (exit {run.returncode}):\n"
                                       + run.stderr[-2000:])
    return {label: statistics.median(runs) for label, runs in seconds.items()}


def bench_cluster(repeats: int) -> dict:
    """Seconds of the 300-trial oracle study (wall, and its simulation phase from
    results.json) in the pool of 2 and of 1 and on Dask LocalClusters of 2 and 1 workers,
    each in a fresh process and an empty output folder: per label, the list of every
    repeat's (wall, simulating). The order is reversed every other repeat, so that a
    machine that slows down or speeds up during the benchmark favours no label."""
    import json
    import os
    import subprocess
    import tempfile
    runs = {"pool (--jobs 2)": ["--jobs", "2"], "local:2": ["--scheduler", "local:2"],
            "pool (--jobs 1)": ["--jobs", "1"], "local:1": ["--scheduler", "local:1"]}
    seconds = {label: [] for label in runs}
    command = [sys.executable, "-m", "esec_drake.cli.study", "--perception", "oracle"]
    with tempfile.TemporaryDirectory(prefix="esec_bench_") as tmp:
        for k in range(repeats):
            order = list(runs.items()) if k % 2 == 0 else list(runs.items())[::-1]
            for label, options in order:
                out = os.path.join(tmp, f"{k}-{'-'.join(options).strip('-')}")
                print(f"(i) study {k + 1}/{repeats}, {label} ...", flush=True)
                start = time.perf_counter()
                run = subprocess.run(command + options + ["--out", out], cwd=tmp,
                                     stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
                wall = time.perf_counter() - start
                if run.returncode:
                    raise RuntimeError(f"the study ({label}) failed (exit {run.returncode}):\n"
                                       + run.stderr[-2000:])
                with open(os.path.join(out, "results.json")) as f:
                    simulating = json.load(f)["summary"]["chains"][0]["seconds"]
                seconds[label].append((wall, simulating))
    return seconds


def bench_rasterizer_threads(repeats: int, seconds: float) -> dict:
    """Rows (b) 320x240, (e) and (f) in fresh processes with LP_NUM_THREADS=0 and with
    Mesa's default (one thread per core): per row and setting, every repeat's figure."""
    import json
    import os
    import subprocess
    rows = {"(b) camera pipeline 320x240, frames/s":
            f"bench_scene('camera', 320, 240, {seconds}, 1)['fps']",
            "(e) robot cell, one arm + camera, x real time":
            "bench_robot_cell('camera', 1)['rtf']",
            "(f) full loop, sequence 1, esec, x real time": "bench_game(1)['rtf']"}
    settings = {"LP_NUM_THREADS=0": "0", f"LP_NUM_THREADS={os.cpu_count()} (Mesa's default)":
                str(os.cpu_count())}
    figures = {row: {label: [] for label in settings} for row in rows}
    for k in range(repeats):
        order = list(settings.items()) if k % 2 == 0 else list(settings.items())[::-1]
        for row, call in rows.items():
            for label, value in order:
                print(f"(j) {k + 1}/{repeats} {row.split(',')[0]}, {label} ...", flush=True)
                code = f"import json; from esec_drake.cli.bench import *; print(json.dumps({call}))"
                run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                                     env={**os.environ, "LP_NUM_THREADS": value})
                if run.returncode:
                    raise RuntimeError(f"{row} with {label} failed:\n" + run.stderr[-2000:])
                figures[row][label].append(json.loads(run.stdout.splitlines()[-1]))
    return figures


def bench_human_study(repeats: int) -> dict:
    """Seconds from opening the page to the consent page, to the first trial ready and
    to its first frame; from an answer to the next frame; and the stimuli's sizes."""
    import os
    import re
    import subprocess
    import tempfile

    from playwright.sync_api import sync_playwright

    from esec_drake.cli.human_study import DEFAULT_STIMULI
    from esec_drake.human_study.participants import CHROMIUM
    times = {"consent page": [], "first trial ready": [], "first frame": [], "next frame": []}
    with tempfile.TemporaryDirectory(prefix="esec_bench_") as tmp:
        server = subprocess.Popen(
            [sys.executable, "-m", "esec_drake.cli", "human-study", "serve", "--db",
             os.path.join(tmp, "bench.sqlite"), "--port", "0", "--stimuli", DEFAULT_STIMULI],
            stdout=subprocess.PIPE, text=True)
        try:
            url = re.search(r"at (http://\S+)", server.stdout.readline()).group(1)
            with sync_playwright() as p:
                browser = p.chromium.launch(executable_path=CHROMIUM, headless=True)
                for _ in range(repeats):
                    page = browser.new_context().new_page()   # a new participant
                    start = time.perf_counter()
                    page.goto(url)
                    page.wait_for_selector("#agree")
                    times["consent page"].append(time.perf_counter() - start)
                    page.click("#agree")
                    page.wait_for_function("window.esecState.phase === 'ready'")
                    times["first trial ready"].append(time.perf_counter() - start)
                    page.keyboard.press("Space")
                    page.wait_for_function("window.esecState.player.frame >= 0", polling="raf")
                    times["first frame"].append(time.perf_counter() - start)
                    page.keyboard.press("Space")                 # the press
                    page.wait_for_function("window.esecState.phase === 'asking'")
                    page.click("#choices button")
                    answered = time.perf_counter()
                    page.wait_for_function("window.esecState.phase === 'ready'")
                    page.keyboard.press("Space")
                    page.wait_for_function("window.esecState.player.frame >= 0", polling="raf")
                    times["next frame"].append(time.perf_counter() - answered)
                    page.context.close()
                browser.close()
        finally:
            server.send_signal(2)
            server.wait(timeout=30)
    sizes = [os.path.getsize(os.path.join(DEFAULT_STIMULI, f))
             for f in os.listdir(DEFAULT_STIMULI) if f.endswith(".json")]
    return {**{k: statistics.median(v) for k, v in times.items()},
            "stimuli": len(sizes), "median kB": statistics.median(sizes) / 1e3,
            "max kB": max(sizes) / 1e3}


def parser() -> CommandParser:
    p = CommandParser("bench", __doc__)
    p.add_argument("--repeats", type=int, default=3, help="runs of each benchmark, 1..100; "
                   "the median is reported (default 3)")
    p.add_argument("--seconds", type=float, default=6.0,
                   help="simulated seconds per scene run, 0.5..120 (default 6)")
    p.add_argument("--study-baseline", metavar="REV",
                   help="only (g): the 300-trial oracle study at git revision REV and at this "
                        "code, side by side (about 2 x 3 minutes per repeat)")
    p.add_argument("--cluster", action="store_true",
                   help="only (i): the 300-trial oracle study in pools of 2 and 1 and on "
                        "Dask LocalClusters of 2 and 1 workers (about 8 minutes per repeat)")
    p.add_argument("--rasterizer-threads", action="store_true",
                   help="only (j): rows (b), (e), (f) with Mesa's rasterizer threads off (as "
                        "this code sets them) and at Mesa's default (about 4 minutes per repeat)")
    p.add_argument("--human-study", action="store_true",
                   help="only (h): the human experiment's page load in headless Chromium")
    return p


def main(argv=None) -> int:
    return run_main(parser(), bench, argv)


def bench(args) -> int:
    in_range(args.repeats, "--repeats", 1, 100, integer=True)
    in_range(args.seconds, "--seconds", 0.5, 120.0)
    if args.study_baseline is not None and not args.study_baseline.strip():
        raise BadInput("--study-baseline: give a git revision")
    alone = [name for name, given in (("--study-baseline", args.study_baseline is not None),
                                      ("--cluster", args.cluster),
                                      ("--rasterizer-threads", args.rasterizer_threads),
                                      ("--human-study", args.human_study)) if given]
    if len(alone) > 1:
        raise BadInput(f"{' and '.join(alone)}: each runs alone; give one of them")
    if args.cluster:
        try:
            t = bench_cluster(args.repeats)
        except RuntimeError as e:
            log.error("%s", e)
            return EXIT_UNFINISHED
        print(f"{'(i) oracle study, 300 trials, empty cache':44} {'wall s':>8} {'simulating s':>13}  target")
        median = {label: tuple(statistics.median(r[i] for r in runs) for i in (0, 1))
                  for label, runs in t.items()}
        for label, (w, sim) in median.items():
            each = ", ".join(f"{r[1]:.1f}" for r in t[label])
            print(f"{'    ' + label:44} {w:8.1f} {sim:13.1f}  (simulating, each run: {each})")
        for what, slow, fast, target in (
                ("local:2 / pool (--jobs 2)", "local:2", "pool (--jobs 2)", "<= 1.1"),
                ("speed-up, local:1 / local:2", "local:1", "local:2", ">= 1.8"),
                ("speed-up, pool: --jobs 1 / --jobs 2", "pool (--jobs 1)", "pool (--jobs 2)", "")):
            # the median of each repeat's ratio: runs of one repeat are minutes apart
            ratios = [statistics.median(a[i] / b[i] for a, b in zip(t[slow], t[fast]))
                      for i in (0, 1)]
            print(f"{'    ' + what:44} {ratios[0]:8.2f} {ratios[1]:13.2f}  {target}")
        return 0
    if args.rasterizer_threads:
        try:
            figures = bench_rasterizer_threads(args.repeats, args.seconds)
        except RuntimeError as e:
            log.error("%s", e)
            return EXIT_UNFINISHED
        for row, runs in figures.items():
            (new, a), (old, b) = runs.items()
            print(row)
            for label, values in runs.items():
                each = ", ".join(f"{v:.2f}" for v in values)
                print(f"    {label:40} {statistics.median(values):8.2f}  (each run: {each})")
            ratio = statistics.median(x / y for x, y in zip(a, b))
            print(f"    {'ratio, ' + new.split()[0] + ' / default':40} {ratio:8.2f}")
        return 0
    if args.human_study:
        r = bench_human_study(args.repeats)
        print(f"{'(h) human experiment page, headless Chromium':44} {'s':>8}  target")
        for what in ("consent page", "first trial ready", "first frame"):
            print(f"{'    open -> ' + what:44} {r[what]:8.2f}  {'<= 2 s' if what == 'first frame' else ''}")
        print(f"{'    an answer -> the next scene, first frame':44} {r['next frame']:8.2f}")
        print(f"{'    stimuli: ' + str(r['stimuli']) + ', kB median / max':44} "
              f"{r['median kB']:8.0f} / {r['max kB']:.0f}  a few MB at most")
        return 0
    if args.study_baseline:
        try:
            times = bench_study(args.study_baseline, args.repeats)
        except ValueError as e:
            raise BadInput(f"--study-baseline: {e}") from None
        except RuntimeError as e:
            log.error("%s", e)
            return EXIT_UNFINISHED
        (old, t_old), (_, t_new) = times.items()
        print(f"{'(g) oracle study, 300 trials, empty cache':44} {'wall s':>8}  target")
        print(f"{'    at ' + old:44} {t_old:8.1f}")
        print(f"{'    this code':44} {t_new:8.1f}  <= 1.5 x {old}")
        print(f"{'    ratio':44} {t_new / t_old:8.2f}")
        return 0
    rows = [bench_tracks(args.repeats),
            bench_scene("camera", 320, 240, args.seconds, args.repeats),
            bench_scene("camera", 640, 480, args.seconds, args.repeats),
            bench_scene("oracle", 320, 240, args.seconds, args.repeats)]
    targets = {"(a)": 1000.0, "(b) camera pipeline 320x240": 30.0}
    print(f"{'benchmark':58} {'frames/s':>9} {'x 30 fps':>9}  target")
    for r in rows:
        target = next((f">= {v:g} fps" for k, v in targets.items() if r["what"].startswith(k)), "")
        print(f"{r['what']:58} {r['fps']:9.0f} {r['fps'] / CAMERA_RATE:9.1f}  {target}")
    print(f"{'(c) chaining, 1.2 million cases (Table 1 draws x 120 orders)':58} "
          f"{bench_chain(args.repeats):8.2f} s {'':9}  <= 2 s")
    from esec_drake.prediction.predictor_core import bench_update
    print(f"{'(d) Predictor update, 200 templates, column 8':58} "
          f"{bench_update(200, 8) * 1000:7.3f} ms {'':9}  <= 1 ms")
    for r, target in ((bench_robot_cell("camera", args.repeats), "RTF >= 3"),
                      (bench_robot_cell("oracle", args.repeats), ""),
                      (bench_game(args.repeats), "RTF >= 2"),
                      (bench_game(args.repeats, "oracle"), "")):
        failed = "" if r["ok"] else " (a run FAILED)"
        print(f"{r['what']:58} {r['rtf']:7.2f} x real time{failed}  {target}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
