"""What a participant of the human experiment is shown, and what the machine made of it.

A stimulus is one block-world action variant as the study's camera sees it: every
object's box (size, colour, shape) and its pose at each camera frame (30 fps), straight
from the variant's choreography, the same motion the study simulates. The browser draws
the boxes from the camera's own pose and field of view, so the participant sees the
scene the ESEC was computed from (coloured blocks, the red hand block), and the press
time is read on the stimulus's own clock: frame k is at ``k / fps`` seconds, the clock
of the chain's column times.

Beside the frames, each stimulus carries what the paper compares people with: the
variant's ESEC (the study's oracle chain, cached and simulated by the study's own
``ChainSource``), its column times, the hand's first appearance ``t0``, ``tot`` and the
ESEC's prediction (action, column, time) with the packaged library.

Stimulus files are ``<folder>/<action>-<variant>.json``; a file made under another key
(chain format, Drake, the library's thresholds) is made again.
"""
from __future__ import annotations

import json
import math
import os
import sys

import numpy as np

from esec_drake.study.progress import Progress, quiet

FORMAT = "esec-stimulus/1"
# training trials show variants the study never evaluates (one per action), so a
# participant meets the 300 evaluation variants only in the trials that count
TRAINING_VARIANT_INDEX = 0


class StimulusError(Exception):
    """A stimulus that cannot be made (one line)."""


def camera_view(scenario) -> dict:
    """The camera as the browser needs it: ``R_WC`` (rows) and ``p_WC`` of the camera
    frame (x right, y down, z forward, Drake's convention), vertical field of view
    (degrees) and the image size."""
    camera = scenario.camera
    X_WC = camera.X_PB.GetDeterministicValue().multiply(camera.X_BC.GetDeterministicValue())
    fov_y = 2.0 * math.atan(0.5 * camera.height / camera.focal_y())
    return {"R_WC": np.round(X_WC.rotation().matrix(), 6).tolist(),
            "p_WC": np.round(X_WC.translation(), 6).tolist(),
            "fov_y_deg": round(math.degrees(fov_y), 4),
            "width": camera.width, "height": camera.height}


def _quaternion(R: np.ndarray) -> list[float]:
    """(w, x, y, z) of rotation matrix R."""
    from pydrake.math import RotationMatrix
    q = RotationMatrix(R).ToQuaternion()
    return [q.w(), q.x(), q.y(), q.z()]


def action_frames(action, fps: float) -> dict:
    """The objects of a ``BlockWorldAction`` and their poses at every frame k / fps up to
    its end: ``frames[k][i]`` is [x, y, z] (mm) of object i's centre, followed by its
    orientation [qw, qx, qy, qz] (units of 1e-4) when it is turned, or None while it does
    not exist (a piece before its split, an object after it)."""
    from esec_drake.block_world.choreography import PARKED
    chor = action.choreography
    count = int(math.floor(action.duration * fps + 1e-9)) + 1
    frames = []
    for k in range(count):
        t = k / fps
        row = []
        for obj in action.objects:
            R, p = chor.pose(obj.name, t)
            if np.allclose(p, PARKED):
                row.append(None)
                continue
            cell = [round(float(v) * 1000.0, 1) for v in p]
            if not np.array_equal(R, np.eye(3)):
                cell += [round(float(v) * 1e4) for v in _quaternion(R)]
            row.append(cell)
        frames.append(row)
    objects = [{"kind": o.kind, "size": [round(s, 5) for s in o.size],
                "colour": [round(c, 3) for c in o.colour[:3]], "shape": o.shape}
               for o in action.objects]
    return {"fps": fps, "duration": round(action.duration, 6), "objects": objects,
            "frames": frames}


def esec_summary(esec, library) -> dict:
    """The chain's column times, t0, tot and the ESEC's causal prediction."""
    from esec_drake.prediction.predictor_core import predict
    prediction = predict(library, esec)
    return {"t0": round(esec.columns[0].t, 6), "tot": round(float(esec.tot), 6),
            "columns": [round(c.t, 6) for c in esec.columns],
            "prediction": {"action": prediction.action, "column": prediction.column,
                           "t": None if prediction.t is None else round(prediction.t, 6)}}


def stimulus_key(library) -> dict:
    from esec_drake.study.chain_cache import CHAIN_FORMAT_VERSION, drake_version
    return {"format": FORMAT, "chain_format": CHAIN_FORMAT_VERSION, "drake": drake_version(),
            "library": {"high": library.high, "gap": library.gap, "ratio": library.ratio,
                        "templates": library.template_count()}}


def stimulus_file(folder: str, action: str, variant: int) -> str:
    return os.path.join(folder, f"{action}-{variant}.json")


def read_stimulus(path: str, key: dict | None = None) -> dict | None:
    """The stimulus in ``path``; None if it is missing, unreadable or of another key."""
    try:
        with open(path) as f:
            data = json.load(f)
    except (OSError, ValueError):
        return None
    if not isinstance(data, dict) or (key is not None and data.get("key") != key):
        return None
    return data


def prepare_stimuli(folder: str, pairs: list[tuple[str, int]], jobs: int = 2) -> dict:
    """{(action, variant): stimulus dict} for ``pairs``, making (and caching in
    ``folder``) the ones missing; chains come from the study's cache in ``folder``."""
    from esec_drake.prediction.library import load_library
    library = load_library(None, "esec")
    key = stimulus_key(library)
    found, missing = {}, []
    for action, variant in pairs:
        data = read_stimulus(stimulus_file(folder, action, variant), key)
        if data is None:
            missing.append((action, variant))
        else:
            found[(action, variant)] = data
    if not missing:
        return found
    # only now Drake and the block world (a server whose stimuli are made starts fast)
    from esec_drake.block_world.figure5_actions import known_actions
    from esec_drake.diagrams.block_world import SCENARIO, load_scenario
    from esec_drake.output_files import write_text
    from esec_drake.study.chain_cache import ChainSource
    if not quiet():
        print(f"stimuli: {len(pairs)}, {len(found)} ready in {folder}, {len(missing)} to make",
              file=sys.stderr)
    # one call per set of variants (the pool's actions share theirs): one worker pool
    by_variants: dict[tuple, list[str]] = {}
    for action in dict.fromkeys(a for a, _ in missing):
        variants = tuple(v for a, v in missing if a == action)
        by_variants.setdefault(variants, []).append(action)
    chains = {}
    with ChainSource(os.path.join(folder, "cache"), jobs) as source:
        for variants, actions in by_variants.items():
            made = source.chains(actions, list(variants), "oracle", label="ESEC of the stimuli")
            for action in actions:
                chains.update({(action, v): e for v, e in zip(variants, made[action])})
    scenario = load_scenario(SCENARIO)
    view, fps = camera_view(scenario), float(scenario.camera.fps)
    bar = Progress("stimuli", len(missing))
    try:
        for action, variant in missing:
            data = {"key": key, "action": action, "variant": variant, "camera": view,
                    **action_frames(known_actions()[action](variant), fps),
                    "esec": esec_summary(chains[(action, variant)], library)}
            # compact: a stimulus is a few hundred frames of a few boxes each
            write_text(stimulus_file(folder, action, variant),
                       json.dumps(data, separators=(",", ":"), allow_nan=False))
            found[(action, variant)] = data
            bar.step()
    finally:
        bar.close()
    return found
