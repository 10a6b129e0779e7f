"""Tracks files for the tests of the commands that read them (encode, encode --predict)."""
import json

import numpy as np

from esec_drake.block_world.actions import hide
from esec_drake.perception.tracks_file import tracks_from_arrays, tracks_to_json


def hide_tracks_file(tmp_path, t0=100.0):
    """The scripted hide as a tracks file whose clock starts at t0 (oracle-like boxes)."""
    act = hide(0)
    times = np.arange(int(act.duration * 30) + 1) / 30
    boxes = np.stack([act.choreography.boxes(act.names, t) for t in times])
    c, b = act.names.index("cover"), act.names.index("block")
    covered = np.all((boxes[:, b, :3] >= boxes[:, c, :3] - 0.01) & (boxes[:, b, 3:] <= boxes[:, c, 3:] + 0.01), axis=1)
    boxes[covered, b] = np.nan
    path = tmp_path / "hide.json"
    path.write_text(json.dumps(tracks_to_json(tracks_from_arrays(act.names, act.kinds, times + t0, boxes))))
    return path
