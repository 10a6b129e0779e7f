"""The study's chains: simulated once, in a worker pool, and cached as ``esec/1`` files
keyed on their inputs.

A chain is cached as ``DIR/chains/<perception>-s<sigma mm>-d<dropout>/<action>-<variant>.json``
with the key it was simulated under in the field ``cache_key`` (``chain_key``):

- ``chain_format``: ``CHAIN_FORMAT_VERSION``, the version of the chain behaviour of this
  code (relations, event chain, perception, the block world's actions and models);
- ``drake``: the installed Drake's version;
- ``scenario``: the ``BlockWorldScenario`` exactly as it is simulated (the block-world
  scenario file with the trial's action, variant, perception and depth noise, seeded
  with ``variants.noise_seed``), written with ``pydrake.common.yaml.yaml_dump_typed`` and
  read back as plain data: action, variant, directives, perception, camera, noise
  sigma/dropout/seed and the ``RelationParams``.

A file whose key differs from the trial's is simulated again ("other inputs"), and so is
a file that is not JSON or not a plausible chain ("unreadable": another format, no or
malformed columns, column times not increasing, ``tot`` missing, negative or not
finite); neither is ever used. Editing the source (a comment, a refactoring) changes no
key and re-simulates nothing: the code's chain behaviour is the explicit
``CHAIN_FORMAT_VERSION``. The golden chains (``tests/block_world/test_golden_chains.py``)
fail when a chain changes; if the change is meant, bump the version (every cache is then
simulated again) and regenerate them.

A template library records ``library_key`` of its training chains (their key without
what differs from chain to chain: action, variant, noise seed), which the study compares
with the current one (``key_differences``).
"""
from __future__ import annotations

import copy
import importlib.metadata
import json
import math
import os
import sys
import time
import traceback
import zlib

from esec_drake.study.progress import Progress, quiet
from esec_drake.study.variants import noise_seed

# The version of the chain behaviour: the same scenario simulated by code of the same
# CHAIN_FORMAT_VERSION (and the same Drake) gives the same chain. Bump it whenever you change
# what a chain comes out as on purpose (relations, accumulator, perception, the actions'
# choreography, the models), then regenerate the golden chains
# (python tests/block_world/test_golden_chains.py) and rebuild the libraries
# (esec study --build-library): every cached chain of an older version is simulated again.
CHAIN_FORMAT_VERSION = 9

# What a cached chain was found to be (chain_status)
CACHED, MISSING, OTHER_INPUTS, UNREADABLE = "cached", "missing", "other inputs", "unreadable"
# The parts of a chain's key that differ from chain to chain (not in a library's key)
PER_CHAIN = (("scenario", "action"), ("scenario", "variant"), ("scenario", "noise", "seed"))


class StudyFailed(Exception):
    """A simulation failed: one line on stderr (after the worker's traceback), exit 1."""


def drake_version() -> str:
    return importlib.metadata.version("drake")


def chain_scenario(action: str, variant: int, perception: str, sigma_mm: float = 0.0,
                   dropout: float = 0.0, **overrides):
    """The ``BlockWorldScenario`` of one trial: the block-world scenario file with the
    action, variant, perception and depth noise (``sigma_mm`` in mm, pixel ``dropout``,
    seeded with ``noise_seed(action, variant)``); ``overrides`` replace further fields
    (e.g. ``relations=RelationParams(...)``). ``simulate_scene`` builds the same."""
    from esec_drake.diagrams.block_world import SCENARIO, DepthNoiseConfig, load_scenario
    noise = DepthNoiseConfig(sigma_mm / 1000.0, dropout, noise_seed(action, variant))
    return load_scenario(SCENARIO, action=action, variant=variant, perception=perception,
                         noise=noise, **overrides)


def chain_key(scenario) -> dict:
    """The cache key of the chain of ``scenario`` (see the module docstring)."""
    from pydrake.common.yaml import yaml_dump_typed, yaml_load
    return {"chain_format": CHAIN_FORMAT_VERSION, "drake": drake_version(),
            "scenario": yaml_load(data=yaml_dump_typed(scenario))}


def library_key(key: dict) -> dict:
    """A chain key without its per-chain parts (``PER_CHAIN``): what a library's training
    chains share (chain format, Drake version, directives, perception, camera, noise level,
    relation parameters)."""
    key = copy.deepcopy(key)
    for path in PER_CHAIN:
        node = key
        for name in path[:-1]:
            node = node.get(name, {}) if isinstance(node, dict) else {}
        if isinstance(node, dict):
            node.pop(path[-1], None)
    return key


def key_differences(recorded, current, prefix: str = "") -> list[str]:
    """The leaves where two keys differ, as ``"path: recorded -> current"``."""
    if isinstance(recorded, dict) and isinstance(current, dict):
        out = []
        for name in list(dict.fromkeys([*recorded, *current])):
            out += key_differences(recorded.get(name), current.get(name),
                                   f"{prefix}.{name}" if prefix else name)
        return out
    return [] if recorded == current else [f"{prefix or 'key'}: {recorded!r} -> {current!r}"]


def chain_folder(out: str, perception: str, sigma_mm: float, dropout: float) -> str:
    return os.path.join(out, "chains", f"{perception}-s{sigma_mm:g}-d{dropout:g}")


def chain_file(folder: str, action: str, variant: int) -> str:
    return os.path.join(folder, f"{action}-{variant}.json")


def _finite(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def plausible_chain(data):
    """The ``Esec`` of an esec/1 document that could be a simulated chain; raises
    ValueError naming the field otherwise (format, pairs, columns and their cells, column
    times strictly increasing, frames never decreasing, ``tot`` a finite number >= 0)."""
    from esec_drake.event_chain.port_types import Esec
    if not isinstance(data, dict) or data.get("format") != "esec/1":
        raise ValueError("format: not an esec/1 document")
    pairs = data.get("pairs")
    if not isinstance(pairs, list) or not pairs:
        raise ValueError("pairs: missing")
    if not isinstance(data.get("roles"), dict):
        raise ValueError("roles: missing")
    columns = data.get("columns")
    if not isinstance(columns, list) or not columns:
        raise ValueError("columns: missing or empty")
    last_t = last_frame = None
    for i, c in enumerate(columns):
        if not isinstance(c, dict) or not _finite(c.get("t")) or not isinstance(c.get("frame"), int):
            raise ValueError(f"columns[{i}]: no time or frame")
        for row in ("tn", "ssr", "dsr"):
            cells = c.get(row)
            if (not isinstance(cells, list) or len(cells) != len(pairs)
                    or not all(isinstance(x, str) for x in cells)):
                raise ValueError(f"columns[{i}].{row}: not {len(pairs)} cells")
        if last_t is not None and not (c["t"] > last_t and c["frame"] >= last_frame):
            raise ValueError(f"columns[{i}].t: not after the column before")
        last_t, last_frame = c["t"], c["frame"]
    tot = data.get("tot")
    if not _finite(tot) or tot < 0:
        raise ValueError(f"tot: {tot!r} is not a duration")
    return Esec.from_json(data)


def chain_status(path: str, key: dict):
    """(Esec, CACHED) if ``path`` holds a plausible chain cached under ``key``, else
    (None, MISSING | OTHER_INPUTS | UNREADABLE)."""
    try:
        with open(path) as f:
            data = json.load(f)
    except FileNotFoundError:
        return None, MISSING
    except (OSError, ValueError):   # not JSON (UnicodeDecodeError is a ValueError)
        return None, UNREADABLE
    try:
        esec = plausible_chain(data)
    except (ValueError, KeyError, TypeError, AttributeError):
        return None, UNREADABLE
    if data.get("cache_key") != key:
        return None, OTHER_INPUTS
    return esec, CACHED


def _simulate_task(task):
    """Worker: simulate one (action, variant, perception, sigma_mm, dropout, overrides, key):
    the scenario is made again here and must have the parent's key."""
    action, variant, perception, sigma_mm, dropout, overrides, key = task
    try:
        from esec_drake.diagrams.block_world import build_block_world, simulate
        scenario = chain_scenario(action, variant, perception, sigma_mm, dropout, **overrides)
        if chain_key(scenario) != key:
            raise RuntimeError("the worker's scenario is not the one its key was made from")
        esec = simulate(build_block_world(scenario))
        return task, esec.to_json(), None
    except Exception as e:  # reported by the parent with the worker's traceback
        return task, None, (f"{type(e).__name__}: {str(e).splitlines()[0] if str(e) else ''}",
                            traceback.format_exc())


def _worker_init():
    import esec_drake.diagrams.block_world  # noqa: F401  (Drake and the scene once per worker)


def _task_key(task) -> str:
    """A task's name on a Dask scheduler (its dashboard and logs): the trial and a digest
    of its key, unique within a study."""
    action, variant, perception, sigma_mm, dropout, _, key = task
    digest = zlib.crc32(json.dumps(key, sort_keys=True).encode())
    return f"esec-chain-{action}-{variant}-{perception}-s{sigma_mm:g}-d{dropout:g}-{digest:08x}"


class ChainSource:
    """Simulates chains (in a worker pool when jobs > 1, or on a Dask cluster) and caches
    them as esec/1 files.

    ``scheduler`` (``local[:N]`` or a scheduler's address, ``esec_drake.study.cluster``)
    runs each simulation as a Dask task instead of in the pool; it is reached when the
    source is made (``SchedulerError`` if it cannot be). ``overrides`` replace fields of
    every chain's scenario (e.g. ``relations=``); they are part of each chain's key."""

    def __init__(self, out: str, jobs: int, scheduler: str | None = None, **overrides):
        self.out, self.jobs, self.overrides, self._pool = out, jobs, overrides, None
        # per request of chains(): folder, chains, cached, simulated, stale, unreadable,
        # seconds, runner
        self.log = []
        self._dask = None
        if scheduler is not None:
            from esec_drake.study.cluster import DaskRunner
            self._dask = DaskRunner(scheduler)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self._pool is not None:
            if exc[0] is None:
                self._pool.close()
            else:
                self._pool.terminate()
            self._pool.join()
            self._pool = None
        if self._dask is not None:
            self._dask.close()
            self._dask = None

    def scenario(self, action: str, variant: int, perception: str, sigma_mm: float = 0.0,
                 dropout: float = 0.0):
        return chain_scenario(action, variant, perception, sigma_mm, dropout, **self.overrides)

    def library_key(self) -> dict:
        """The library key of training chains made now (oracle, no noise); any action and
        variant will do, they are not part of it."""
        return library_key(chain_key(self.scenario("hide", 0, "oracle")))

    def _map(self, tasks):
        if self._dask is not None:
            return self._dask.map(_simulate_task, tasks, _task_key)
        if self.jobs == 1 or len(tasks) == 1:
            return map(_simulate_task, tasks)
        if self._pool is None:
            import multiprocessing
            ctx = multiprocessing.get_context("spawn")  # Drake/EGL: no fork after import
            self._pool = ctx.Pool(self.jobs, initializer=_worker_init)
        return self._pool.imap_unordered(_simulate_task, tasks, chunksize=1)

    def chains(self, actions, variants, perception: str, sigma_mm: float = 0.0,
               dropout: float = 0.0, label: str = "") -> dict:
        """{action: [Esec per variant, in order]}, simulating what is not cached."""
        return self.chains_many([(actions, variants, perception, sigma_mm, dropout)], label)[0]

    def chains_many(self, requests, label: str = "") -> list[dict]:
        """``chains`` of several (actions, variants, perception, sigma_mm, dropout) at
        once (a sweep's levels): one computation, one progress bar for all of them. Each
        request gets its entry in ``log``; the computation's seconds are in the first."""
        from esec_drake.event_chain.port_types import Esec
        from esec_drake.output_files import write_json
        found, tasks, files, logs = {}, [], {}, []
        for actions, variants, perception, sigma_mm, dropout in requests:
            folder = chain_folder(self.out, perception, sigma_mm, dropout)
            counts = {CACHED: 0, OTHER_INPUTS: 0, UNREADABLE: 0, MISSING: 0}
            for action in actions:
                for variant in variants:
                    trial = (action, variant, perception, sigma_mm, dropout)
                    key = chain_key(self.scenario(action, variant, perception, sigma_mm, dropout))
                    files[trial] = chain_file(folder, action, variant)
                    esec, status = chain_status(files[trial], key)
                    counts[status] += 1
                    if esec is not None:
                        found[trial] = esec
                    else:
                        tasks.append((action, variant, perception, sigma_mm, dropout,
                                      self.overrides, key))
            total = len(actions) * len(variants)
            stale, unreadable = counts[OTHER_INPUTS], counts[UNREADABLE]
            why = ([f"{stale} made from other inputs"] if stale else []) + \
                  ([f"{unreadable} unreadable"] if unreadable else [])
            note = f" (re-simulating {', '.join(why)})" if why else ""
            name = label or os.path.basename(folder)
            if label and len(requests) > 1:
                name = f"{label}, {os.path.basename(folder)}"
            if not quiet():
                print(f"{name}: {total} chains, "
                      f"{counts[CACHED]} cached in {folder}, {total - counts[CACHED]} to "
                      f"simulate{note}", file=sys.stderr)
            logs.append({"folder": folder, "chains": total, "cached": counts[CACHED],
                         "simulated": total - counts[CACHED], "stale": stale,
                         "unreadable": unreadable})
        start = time.perf_counter()
        if tasks:
            bar = Progress(label or ", ".join(os.path.basename(log["folder"]) for log in logs),
                           len(tasks))
            try:
                for task, data, error in self._map(tasks):
                    trial = task[:5]
                    if error is not None:
                        bar.close()
                        sys.stderr.write(error[1])
                        raise StudyFailed(f"simulating {trial[0]} variant {trial[1]} "
                                          f"({trial[2]}): {error[0]}")
                    write_json(files[trial], {**data, "cache_key": task[-1]})
                    found[trial] = Esec.from_json(data)
                    bar.step()
            finally:
                bar.close()
        seconds = round(time.perf_counter() - start, 2)
        for k, log in enumerate(logs):   # one computation: its seconds in the first log
            self.log.append({**log, "chain_format": CHAIN_FORMAT_VERSION,
                             "drake": drake_version(), "seconds": seconds if k == 0 else 0.0,
                             "runner": self.runner()})
        return [{a: [found[(a, v, perception, sigma_mm, dropout)] for v in variants]
                 for a in actions}
                for actions, variants, perception, sigma_mm, dropout in requests]

    def runner(self) -> str:
        """Where the simulations ran: "pool:N", "local:N" or the scheduler's address."""
        if self._dask is not None:
            return self._dask.spec
        return f"pool:{self.jobs}"
