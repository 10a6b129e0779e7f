"""Sanity checks of the held-out recording generator (not of recognition: the evaluation
of the encoder on these recordings is evaluate.py's job, and is reported, not asserted)."""
from __future__ import annotations

import importlib.util
import json
import os

import numpy as np
import pytest

from esec_drake.perception.tracks_file import load_tracks

_HERE = os.path.dirname(os.path.abspath(__file__))


def _module(name: str):
    spec = importlib.util.spec_from_file_location(f"recordings_{name}", os.path.join(_HERE, f"{name}.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


# make_recordings puts this folder on sys.path and imports scripted_actions from there.
make_recordings = _module("make_recordings")
sa = make_recordings.sa

PAUSES = (0.1, 0.7, 1.5)
GRIPPED = {"hide": "cover", "uncover": "cover", "cut": "knife", "chop": "cleaver",
           "take_down": "top", "put_on_top": "cube", "shake": "block", "lay": "pillar",
           "push": "block", "stir": "stick"}


@pytest.fixture(scope="module")
def grid(tmp_path_factory):
    out = tmp_path_factory.mktemp("recordings")
    paths = make_recordings.write_grid(str(out), sa.ACTIONS, PAUSES, (1.0,))
    return {os.path.basename(p): p for p in paths}


def _tracks(grid, action, pause):
    return load_tracks(grid[sa.file_name(action, pause, 1.0)])


def test_grid_names_and_format(grid):
    assert len(grid) == len(sa.ACTIONS) * len(PAUSES)
    assert sa.file_name("take_down", 0.1, 1.0) == "take_down_p0.1_s1.0.json"
    for path in grid.values():
        with open(path) as f:
            data = json.load(f)
        assert data["format"] == "esec-tracks/1" and data["fps"] == 30
        assert data["view"] == {"right": [1.0, 0.0, 0.0], "forward": [0.0, 1.0, 0.0],
                                "up": [0.0, 0.0, 1.0]}
        kinds = [o["kind"] for o in data["objects"]]
        assert kinds.count("hand") == 1 and kinds.count("ground") == 1
        tracks = load_tracks(path)
        assert not os.path.exists(os.path.splitext(path)[0] + ".clouds.npz")
        assert np.allclose(np.diff(tracks.times), 1 / 30)
        table = tracks.boxes[:, tracks.kinds.index("ground")]
        assert np.all(table[:, 5] == 0.0)


@pytest.mark.parametrize("action", sa.ACTIONS)
def test_hand_touches_the_gripped_object_only(grid, action):
    for pause in PAUSES:
        tracks = _tracks(grid, action, pause)
        assert sa.hand_contacts(tracks) == {GRIPPED[action]}
        hand = tracks.kinds.index("hand")
        ground = tracks.kinds.index("ground")
        seen = np.flatnonzero(tracks.visible[:, hand])
        # the hand comes and goes: free at its first and last appearance, never on the table
        for k in (seen[0], seen[-1]):
            others = [i for i, kind in enumerate(tracks.kinds) if kind == "object"
                      and tracks.visible[k, i]]
            assert not any(sa.touches(tracks.boxes[k, hand], tracks.boxes[k, i]) for i in others)
        assert not any(sa.touches(tracks.boxes[k, hand], tracks.boxes[k, ground]) for k in seen)


@pytest.mark.parametrize("action", sa.ACTIONS)
def test_pause_is_the_rest_between_touch_and_first_move(grid, action):
    durations = []
    for pause in PAUSES:
        tracks = _tracks(grid, action, pause)
        hand = tracks.kinds.index("hand")
        obj = tracks.names.index(GRIPPED[action])
        touching = [k for k in range(tracks.frame_count)
                    if tracks.visible[k, hand] and tracks.visible[k, obj]
                    and sa.touches(tracks.boxes[k, hand], tracks.boxes[k, obj])]
        first_touch = touching[0]
        moved = np.flatnonzero(np.any(tracks.boxes[:, obj] != tracks.boxes[first_touch, obj], axis=1))
        first_move = int(moved[moved > first_touch][0])
        durations.append(tracks.times[first_move] - tracks.times[first_touch])
    # one frame after the rest ends the object has moved
    assert durations == pytest.approx([p + 1 / 30 for p in PAUSES], abs=0.02)


def test_distractors_never_move(grid):
    for path in grid.values():
        tracks = load_tracks(path)
        for i, name in enumerate(tracks.names):
            if name.startswith("distractor"):
                assert tracks.visible[:, i].all()
                assert np.all(tracks.boxes[:, i] == tracks.boxes[0, i])


@pytest.mark.parametrize("action, food", [("cut", "loaf"), ("chop", "carrot")])
def test_split_destroys_the_original_and_brings_two_pieces(grid, action, food):
    tracks = _tracks(grid, action, 0.7)
    i = tracks.names.index(food)
    left, right = tracks.names.index(f"{food}_left"), tracks.names.index(f"{food}_right")
    split = int(np.argmax(tracks.destroyed[:, i]))
    assert split > 0 and tracks.destroyed[split:, i].all() and not tracks.destroyed[:split, i].any()
    assert tracks.visible[:split, i].all() and not tracks.visible[split:, i].any()
    for piece in (left, right):
        assert not tracks.visible[:split, piece].any() and tracks.visible[split:, piece].all()
    # the pieces fill the original's box but for the blade between them
    whole, a, b = tracks.boxes[split - 1, i], tracks.boxes[split, left], tracks.boxes[split, right]
    assert a[0] == whole[0] and b[3] == whole[3] and a[3] < b[0]


def test_hide_and_uncover_visibility(grid):
    hide = _tracks(grid, "hide", 0.7)
    block, cover = hide.names.index("block"), hide.names.index("cover")
    assert hide.visible[0, block] and not hide.visible[-1, block]
    gone = int(np.argmin(hide.visible[:, block]))
    assert hide.boxes[gone, cover][2] == 0.0                     # the cover rests on the table
    assert np.all(hide.boxes[gone, cover][:2] <= hide.boxes[gone - 1, block][:2])
    uncover = _tracks(grid, "uncover", 0.7)
    block = uncover.names.index("block")
    assert not uncover.visible[0, block] and uncover.visible[-1, block]


def test_lay_turns_the_block(grid):
    tracks = _tracks(grid, "lay", 0.7)
    box = tracks.boxes[:, tracks.names.index("pillar")]
    size_start, size_end = box[0, 3:] - box[0, :3], box[-1, 3:] - box[-1, :3]
    assert size_start == pytest.approx([0.04, 0.05, 0.14])
    assert size_end == pytest.approx([0.14, 0.05, 0.04])
    assert box[-1, 2] == 0.0


def test_stir_stick_inside_the_container(grid):
    tracks = _tracks(grid, "stir", 0.7)
    stick, bowl = (tracks.boxes[:, tracks.names.index(n)] for n in ("stick", "bowl"))
    inside = ((stick[:, 0] > bowl[:, 0]) & (stick[:, 3] < bowl[:, 3]) & (stick[:, 1] > bowl[:, 1])
              & (stick[:, 4] < bowl[:, 4]) & (stick[:, 2] < bowl[:, 5]) & (stick[:, 2] > 0))
    assert inside.sum() / 30 > 2.0                                # seconds of stirring
    centres = (stick[inside, :2] + stick[inside, 3:5]) / 2
    assert np.ptp(centres[:, 0]) > 0.05 and np.ptp(centres[:, 1]) > 0.05  # circles


def test_speed_scales_the_durations():
    slow, fast = sa.make_tracks("push", 0.4, 0.8), sa.make_tracks("push", 0.4, 1.3)
    assert (slow.tot - 0.8) * 0.8 == pytest.approx((fast.tot - 0.8) * 1.3, rel=0.05)
    assert sa.make_tracks("push", 0.4, 1.0).tot == sa.make_tracks("push", 0.4, 1.0).tot
