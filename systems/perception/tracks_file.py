"""Recorded object tracks (``esec-tracks/1``): reading, checking and writing.

A tracks file is JSON::

    {"format": "esec-tracks/1", "fps": 30, "units": "m",
     "view": {"right": [1, 0, 0], "forward": [0, 1, 0], "up": [0, 0, 1]},
     "objects": [{"id": "hand", "kind": "hand"}, {"id": "table", "kind": "ground"},
                 {"id": "cup", "kind": "object"}],
     "frames": [{"t": 0.0, "boxes": {"hand": [0.1, 0.2, 0.5, 0.18, 0.28, 0.58], ...},
                 "destroyed": ["cup"]}, ...]}

Units and frames:
    * times ``t`` are seconds on the recording's clock and strictly increase;
    * boxes are axis-aligned ``[xmin, ymin, zmin, xmax, ymax, zmax]`` in metres in one
      world frame whose ``up`` points against gravity (``units`` must be ``"m"``);
    * ``view`` holds the camera's unit ``right``/``forward``/``up`` axes in that world
      frame (mutually orthogonal); they order left/right, front/back, above/below;
    * ``fps`` is the frame rate: the replay steps at it from the first frame's ``t`` to
      the last's, each step reading the latest frame (``t`` is when a frame was seen).

Objects: exactly one ``"hand"``, exactly one ``"ground"``, any number of ``"object"``.
An object missing from a frame's ``boxes`` is not visible in that frame (its row of
``Tracks.boxes`` is NaN). The hand must be visible in at least one frame: ``Tracks.tot``
runs from its first to its last visible frame. The optional per-frame ``"destroyed"``
list names objects that were split or lost their shape (ESEC "X"); destruction is
permanent, so an object stays destroyed in every later frame whether or not a later frame
repeats it. Other keys, at the top level or in a frame, are ignored.

Point clouds (optional): a NumPy ``.npz`` archive beside the JSON, named
``<stem>.clouds.npz`` for ``<stem>.json`` (or passed as ``load_tracks(path, clouds=...)``).
It holds one array per visible object per frame, named ``"<frame>/<object id>"`` (frame
index from 0, e.g. ``"12/cup"``), each a ``(k, 3)`` float array of points in metres in
the same world frame. Any frame/object may be left out (no cloud then); a cloud for an
object that is not visible in that frame is an error. Write one with
``np.savez(stem + ".clouds.npz", **{f"{k}/{oid}": points, ...})``.

Every problem is reported as one ``TracksError`` whose message is a single line
``<file>: frame <k>: <field>: <what is wrong>`` (no ``frame <k>: `` when the problem is
not inside a frame). Nothing here uses Drake.
"""
from __future__ import annotations

import json
import math
import os
import re
import zipfile
from dataclasses import dataclass, field
from itertools import chain

import numpy as np

from esec_drake.perception.observations import GROUND, HAND, KINDS, ObjectObservations, View

FORMAT = "esec-tracks/1"
UNITS = "m"
# A context time this close below a frame's time already shows that frame: simulator
# clocks reach k/fps only up to rounding.
TIME_TOLERANCE = 1e-9
# Tolerance on |axis| = 1 and axis . axis = 0 for the view axes.
VIEW_TOLERANCE = 1e-6
_AXES = ("x", "y", "z")
_VIEW_AXES = ("right", "forward", "up")
_FRAME_KEY = re.compile(r"(\d+)/(.+)", re.ASCII | re.DOTALL)


class TracksError(ValueError):
    """A tracks file (or tracks arrays) that breaks the ``esec-tracks/1`` contract.

    Attributes:
        file: the file the problem is in (the JSON, the ``.npz``, or ``"<memory>"``).
        frame: the frame index the problem is in, or None.
        field: where in the file, JSON-path-like (``frames[3].boxes.cup[2]``).
        problem: what is wrong.
    """

    def __init__(self, file: str, field: str, problem: str, frame: int | None = None):
        self.file, self.field, self.problem, self.frame = file, field, problem, frame
        where = "" if frame is None else f"frame {frame}: "
        # One line, whatever a quoted value contained.
        super().__init__(f"{file}: {where}{field}: {problem}".replace("\n", "\\n"))


def _show(value) -> str:
    """A short repr of a value for an error message."""
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _is_real(value) -> bool:
    """A JSON number (or numpy scalar); booleans are not numbers here."""
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(
        value, (bool, np.bool_))


def _is_finite_real(value) -> bool:
    if not _is_real(value):
        return False
    try:
        return math.isfinite(float(value))
    except OverflowError:  # an int beyond float range
        return False


@dataclass(frozen=True, eq=False)
class Tracks:
    """Object boxes over a recording, checked against the ``esec-tracks/1`` contract.

    Constructing one checks every array-level rule (times, boxes, kinds, view) and
    raises ``TracksError``; the arrays are made read-only. ``destroyed`` is made
    permanent (once True, True in every later frame).

    Attributes:
        path: where the tracks came from (for messages), or ``"<memory>"``.
        fps: nominal frame rate, 1/s.
        view: the camera axes in the world frame.
        names: object ids; index i of every per-object axis is names[i].
        kinds: "hand", "ground" or "object" per name.
        times: (F,) seconds, strictly increasing.
        boxes: (F, n, 6) metres, world frame; NaN rows where an object is not visible.
        destroyed: (F, n) bool.
        clouds: per frame, per object, a (k, 3) float array of world points in metres
            or None; None altogether when there is no cloud file. (``load_tracks``
            checks the points; the constructor checks only the nesting.)
        visible: (F, n) bool, derived: the box row is not NaN.
    """

    path: str
    fps: float
    view: View
    names: tuple[str, ...]
    kinds: tuple[str, ...]
    times: np.ndarray = field(repr=False)
    boxes: np.ndarray = field(repr=False)
    destroyed: np.ndarray = field(repr=False)
    clouds: list[list[np.ndarray | None]] | None = field(default=None, repr=False)
    visible: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        set_ = object.__setattr__  # frozen: normalise the fields once, here
        set_(self, "names", tuple(self.names))
        set_(self, "kinds", tuple(self.kinds))
        _check_objects(self.path, self.names, self.kinds)
        set_(self, "fps", _checked_fps(self.path, self.fps))
        set_(self, "view", _checked_view(self.path, self.view))
        times = _read_only(_checked_times(self.path, self.times))
        set_(self, "times", times)
        boxes = _read_only(_checked_boxes(self.path, self.names, self.kinds, times.size,
                                          self.boxes))
        set_(self, "boxes", boxes)
        visible = ~np.isnan(boxes[:, :, 0])
        set_(self, "visible", _read_only(visible))
        set_(self, "destroyed", _read_only(_checked_destroyed(self.path, boxes.shape[:2],
                                                              self.destroyed)))
        if self.clouds is not None:
            _check_cloud_lists(self.path, self.clouds, boxes.shape[:2])

    @property
    def frame_count(self) -> int:
        return int(self.times.size)

    @property
    def tot(self) -> float:
        """Seconds from the hand's first to its last visible frame (the paper's Tot)."""
        seen = np.flatnonzero(self.visible[:, self.kinds.index(HAND)])
        return float(self.times[seen[-1]] - self.times[seen[0]])

    def frame_at(self, t: float) -> int:
        """Index of the last frame whose time is <= t (frame 0 before the first)."""
        k = int(np.searchsorted(self.times, t + TIME_TOLERANCE, side="right")) - 1
        return max(k, 0)

    def observations(self, k: int) -> ObjectObservations:
        """What was seen in frame k. ``clouds`` is None when frame k has no cloud."""
        if not 0 <= k < self.frame_count:
            raise IndexError(f"{self.path}: frame {k} out of range 0..{self.frame_count - 1}")
        clouds = None
        if self.clouds is not None and any(c is not None for c in self.clouds[k]):
            clouds = tuple(self.clouds[k])
        return ObjectObservations(
            t=float(self.times[k]), frame=int(k), names=self.names, kinds=self.kinds,
            boxes=self.boxes[k], visible=self.visible[k], destroyed=self.destroyed[k],
            clouds=clouds)


def _read_only(array: np.ndarray) -> np.ndarray:
    array.setflags(write=False)
    return array


# --- array-level rules, shared by the file reader and tracks_from_arrays ---------------

def _check_objects(path: str, names: tuple, kinds: tuple) -> None:
    if not names:
        raise TracksError(path, "objects", "expected a non-empty list of objects")
    if len(kinds) != len(names):
        raise TracksError(path, "objects", f"{len(names)} names but {len(kinds)} kinds")
    first_index: dict[str, int] = {}
    for i, (name, kind) in enumerate(zip(names, kinds)):
        if not isinstance(name, str) or not name:
            raise TracksError(path, f"objects[{i}].id",
                              f"expected a non-empty string, got {_show(name)}")
        if name in first_index:
            raise TracksError(path, f"objects[{i}].id",
                              f"duplicate id {name!r} (also objects[{first_index[name]}])")
        first_index[name] = i
        if kind not in KINDS:
            raise TracksError(path, f"objects[{i}].kind",
                              f"expected one of {', '.join(map(repr, KINDS))}, got {_show(kind)}")
    for needed in (HAND, GROUND):
        having = [n for n, k in zip(names, kinds) if k == needed]
        if len(having) != 1:
            listed = f" ({', '.join(map(repr, having))})" if having else ""
            raise TracksError(path, "objects", f"expected exactly one object of kind "
                              f"{needed!r}, got {len(having)}{listed}")


def _checked_fps(path: str, fps) -> float:
    if not _is_finite_real(fps) or not fps > 0:
        raise TracksError(path, "fps", f"expected a positive finite number, got {_show(fps)}")
    return float(fps)


def _checked_view(path: str, view: View) -> View:
    axes = {}
    for name in _VIEW_AXES:
        value = getattr(view, name)
        if (not isinstance(value, (tuple, list, np.ndarray)) or len(value) != 3
                or not all(_is_finite_real(c) for c in value)):
            raise TracksError(path, f"view.{name}",
                              f"expected 3 finite numbers, got {_show(value)}")
        axes[name] = np.array(value, dtype=float)
        length = float(np.linalg.norm(axes[name]))
        if abs(length - 1.0) > VIEW_TOLERANCE:
            raise TracksError(path, f"view.{name}",
                              f"expected a unit vector, got length {length:.9g}")
    for a, b in (("right", "forward"), ("right", "up"), ("forward", "up")):
        dot = float(axes[a] @ axes[b])
        if abs(dot) > VIEW_TOLERANCE:
            raise TracksError(path, "view", f"{a} and {b} are not orthogonal "
                              f"({a} . {b} = {dot:.9g})")
    return View(**{name: tuple(float(c) for c in axis) for name, axis in axes.items()})


def _checked_times(path: str, times) -> np.ndarray:
    times = np.array(times, dtype=float)  # a copy: the caller's array stays writable
    if times.ndim != 1 or times.size == 0:
        raise TracksError(path, "frames", f"expected at least one frame (times of shape "
                          f"(F,)), got shape {times.shape}")
    bad = np.flatnonzero(~np.isfinite(times))
    if bad.size:
        k = int(bad[0])
        raise TracksError(path, f"frames[{k}].t", f"expected a finite number, got {float(times[k])}",
                          frame=k)
    bad = np.flatnonzero(np.diff(times) <= 0)
    if bad.size:
        k = int(bad[0]) + 1
        now, before = float(times[k]), float(times[k - 1])
        raise TracksError(path, f"frames[{k}].t", f"{now!r} is not after frames[{k - 1}].t"
                          f" = {before!r} (times must strictly increase)", frame=k)
    return times


def _checked_boxes(path: str, names: tuple, kinds: tuple, frame_count: int,
                   boxes) -> np.ndarray:
    boxes = np.array(boxes, dtype=float)
    expected = (frame_count, len(names), 6)
    if boxes.shape != expected:
        raise TracksError(path, "boxes", f"expected shape {expected}, got {boxes.shape}")
    nan_count = np.isnan(boxes).sum(axis=2)
    # A row is either a box (all finite) or "not visible" (all NaN).
    broken = ((nan_count > 0) & (nan_count < 6)) | np.isinf(boxes).any(axis=2)
    if broken.any():
        k, i = (int(v) for v in np.argwhere(broken)[0])
        raise TracksError(path, f"frames[{k}].boxes.{names[i]}", "expected 6 finite numbers "
                          f"(or no box at all), got {boxes[k, i].tolist()}", frame=k)
    inverted = boxes[:, :, :3] > boxes[:, :, 3:]
    if inverted.any():
        k, i, a = (int(v) for v in np.argwhere(inverted)[0])
        lo, hi = float(boxes[k, i, a]), float(boxes[k, i, a + 3])
        raise TracksError(path, f"frames[{k}].boxes.{names[i]}", f"min > max on axis "
                          f"{_AXES[a]} ({_AXES[a]}min = {lo!r} > {_AXES[a]}max = {hi!r})",
                          frame=k)
    hand = kinds.index(HAND)
    if np.isnan(boxes[:, hand, 0]).all():
        raise TracksError(path, "frames", f"the hand {names[hand]!r} has a box in no frame")
    return boxes


def _checked_destroyed(path: str, shape: tuple[int, int], destroyed) -> np.ndarray:
    if destroyed is None:
        return np.zeros(shape, dtype=bool)
    destroyed = np.array(destroyed)
    if destroyed.shape != shape or destroyed.dtype != bool:
        raise TracksError(path, "destroyed", f"expected a bool array of shape {shape}, got "
                          f"{destroyed.dtype} of shape {destroyed.shape}")
    return np.logical_or.accumulate(destroyed, axis=0)  # destruction is permanent


def _check_cloud_lists(path: str, clouds, shape: tuple[int, int]) -> None:
    frame_count, n = shape
    if len(clouds) != frame_count or any(len(per_frame) != n for per_frame in clouds):
        raise TracksError(path, "clouds", f"expected {frame_count} lists of {n} entries")


# --- the JSON file -----------------------------------------------------------------------

def _unique_keys(pairs: list) -> dict:
    """json object hook: a repeated key would silently drop data (e.g. two boxes)."""
    result = dict(pairs)
    if len(result) != len(pairs):
        seen = set()
        for key, _ in pairs:
            if key in seen:
                raise ValueError(f"duplicate key {key!r} in one JSON object")
            seen.add(key)
    return result


# Limits that protect the machine (memory grows with frames x objects, and the relations
# with objects squared): far above any one manipulation, below what exhausts memory.
MAX_FRAMES = 1_000_000
MAX_OBJECTS = 100


def _read_json(path: str):
    if os.path.isdir(path):
        raise TracksError(path, "file", "is a directory, not a tracks file")
    with open(path, "rb") as f:
        raw = f.read()
    try:
        return json.loads(raw, object_pairs_hook=_unique_keys)
    except RecursionError:
        raise TracksError(path, "json", "not a tracks file: nested too deeply") from None
    except json.JSONDecodeError as e:
        raise TracksError(path, "json", f"not valid JSON: {e.msg} at line {e.lineno} "
                          f"column {e.colno}") from None
    except ValueError as e:  # bad UTF-8, or a duplicate key from _unique_keys
        raise TracksError(path, "json", f"not valid JSON: {e}") from None


def _required(path: str, data: dict, key: str):
    if key not in data:
        raise TracksError(path, key, "missing")
    return data[key]


def _parse_header(path: str, data) -> tuple[float, View, tuple, tuple]:
    if not isinstance(data, dict):
        raise TracksError(path, "json", f"expected an object at the top level, got "
                          f"{type(data).__name__}")
    if "format" not in data:
        raise TracksError(path, "format", f"missing (expected {FORMAT!r})")
    if data["format"] != FORMAT:
        raise TracksError(path, "format", f"expected {FORMAT!r}, got {_show(data['format'])}")
    units = _required(path, data, "units")
    if units != UNITS:
        raise TracksError(path, "units", f"expected {UNITS!r} (metres), got {_show(units)}")
    fps = _checked_fps(path, _required(path, data, "fps"))

    view_data = _required(path, data, "view")
    if not isinstance(view_data, dict):
        raise TracksError(path, "view", f"expected an object with {', '.join(_VIEW_AXES)}, "
                          f"got {_show(view_data)}")
    axes = {}
    for name in _VIEW_AXES:
        if name not in view_data:
            raise TracksError(path, f"view.{name}", "missing")
        value = view_data[name]
        if (not isinstance(value, list) or len(value) != 3
                or not all(_is_finite_real(c) for c in value)):
            raise TracksError(path, f"view.{name}",
                              f"expected 3 finite numbers, got {_show(value)}")
        axes[name] = tuple(float(c) for c in value)
    view = View(**axes)

    objects = _required(path, data, "objects")
    if not isinstance(objects, list) or not objects:
        raise TracksError(path, "objects", f"expected a non-empty list of "
                          f"{{\"id\": ..., \"kind\": ...}}, got {_show(objects)}")
    if len(objects) > MAX_OBJECTS:
        raise TracksError(path, "objects", f"{len(objects)} objects: at most {MAX_OBJECTS} "
                          "(every pair's relations are computed in every frame)")
    names, kinds = [], []
    for i, entry in enumerate(objects):
        if not isinstance(entry, dict):
            raise TracksError(path, f"objects[{i}]", f"expected an object with \"id\" and "
                              f"\"kind\", got {_show(entry)}")
        for key in ("id", "kind"):
            if key not in entry:
                raise TracksError(path, f"objects[{i}].{key}", "missing")
        names.append(entry["id"])
        kinds.append(entry["kind"])
    _check_objects(path, tuple(names), tuple(kinds))  # ids, kinds, one hand, one ground
    return fps, view, tuple(names), tuple(kinds)


def _parse_frames(path: str, frames, names: tuple):
    """Times, (F, n, 6) boxes with NaN where absent, and (F, n) destroyed marks."""
    if not isinstance(frames, list) or not frames:
        raise TracksError(path, "frames", f"expected a non-empty list of frames, got "
                          f"{_show(frames)}")
    if len(frames) > MAX_FRAMES:
        raise TracksError(path, "frames", f"{len(frames)} frames: at most {MAX_FRAMES} "
                          "(about 9 hours at 30 fps); split the recording")
    index = {name: i for i, name in enumerate(names)}
    times = np.empty(len(frames))
    destroyed = np.zeros((len(frames), len(names)), dtype=bool)
    box_frame, box_object, box_values = [], [], []  # one entry per box, in file order
    for k, frame in enumerate(frames):
        if not isinstance(frame, dict):
            raise TracksError(path, f"frames[{k}]", f"expected an object with \"t\" and "
                              f"\"boxes\", got {_show(frame)}", frame=k)
        if "t" not in frame:
            raise TracksError(path, f"frames[{k}].t", "missing", frame=k)
        t = frame["t"]
        if not _is_finite_real(t):
            raise TracksError(path, f"frames[{k}].t", f"expected a finite number, got "
                              f"{_show(t)}", frame=k)
        times[k] = t
        if "boxes" not in frame:
            raise TracksError(path, f"frames[{k}].boxes", "missing", frame=k)
        boxes = frame["boxes"]
        if not isinstance(boxes, dict):
            raise TracksError(path, f"frames[{k}].boxes", f"expected an object mapping "
                              f"object ids to boxes, got {_show(boxes)}", frame=k)
        for oid, box in boxes.items():
            i = index.get(oid)
            if i is None:
                raise TracksError(path, f"frames[{k}].boxes.{oid}",
                                  "unknown object id (not in \"objects\")", frame=k)
            box_frame.append(k)
            box_object.append(i)
            box_values.append(box)
        if "destroyed" in frame:
            marks = frame["destroyed"]
            if not isinstance(marks, list):
                raise TracksError(path, f"frames[{k}].destroyed", f"expected a list of "
                                  f"object ids, got {_show(marks)}", frame=k)
            for j, oid in enumerate(marks):
                i = index.get(oid) if isinstance(oid, str) else None
                if i is None:
                    raise TracksError(path, f"frames[{k}].destroyed[{j}]",
                                      f"unknown object id {_show(oid)}", frame=k)
                destroyed[k, i] = True

    values = _box_array(path, box_values, box_frame, box_object, names)
    boxes = np.full((len(frames), len(names), 6), np.nan)
    boxes[box_frame, box_object] = values
    return times, boxes, destroyed


def _box_array(path: str, box_values: list, box_frame: list, box_object: list,
               names: tuple) -> np.ndarray:
    """All boxes as one (m, 6) float array; on any bad box, the error for the first."""
    # Fast path: whole-list checks in C, then one conversion.
    values = None
    if (all(type(b) is list and len(b) == 6 for b in box_values)
            and set(map(type, chain.from_iterable(box_values))) <= {int, float}):
        try:
            values = np.array(box_values, dtype=float).reshape(-1, 6)
        except OverflowError:  # an int beyond float range: let the slow path name it
            values = None
    if values is not None and np.isfinite(values).all():
        return values
    # Slow path: find and name the first bad box.
    for box, k, i in zip(box_values, box_frame, box_object):
        where = f"frames[{k}].boxes.{names[i]}"
        if not isinstance(box, list) or len(box) != 6:
            raise TracksError(path, where, f"expected a list of 6 numbers [xmin, ymin, zmin, "
                              f"xmax, ymax, zmax], got {_show(box)}", frame=k)
        for j, value in enumerate(box):
            if not _is_real(value):
                raise TracksError(path, f"{where}[{j}]", f"expected a number, got "
                                  f"{_show(value)}", frame=k)
            if not _is_finite_real(value):
                raise TracksError(path, f"{where}[{j}]", f"expected a finite number, got "
                                  f"{_show(value)}", frame=k)
    raise AssertionError("a box failed the fast check but no box is bad")  # unreachable


# --- the clouds file ---------------------------------------------------------------------

def default_clouds_path(path: str | os.PathLike) -> str:
    """``<stem>.clouds.npz`` for the tracks file ``<stem>.json``."""
    return os.path.splitext(os.fspath(path))[0] + ".clouds.npz"


def _starts_with(path: str, magic: bytes) -> bool:
    with open(path, "rb") as f:
        return f.read(len(magic)) == magic


def _load_clouds(npz_path: str, names: tuple, visible: np.ndarray) -> list:
    frame_count, n = visible.shape
    index = {name: i for i, name in enumerate(names)}
    clouds: list[list[np.ndarray | None]] = [[None] * n for _ in range(frame_count)]
    if os.path.isdir(npz_path):
        raise TracksError(npz_path, "clouds", "is a directory, not an .npz archive")
    if os.path.exists(npz_path) and not zipfile.is_zipfile(npz_path) \
            and not _starts_with(npz_path, b"\x93NUMPY"):   # (a .npy: said below)
        # (np.load would try it as a pickle, and say so)
        raise TracksError(npz_path, "clouds", "not an .npz archive (a zip of .npy arrays, "
                          "as numpy.savez writes)")
    try:
        archive = np.load(npz_path, allow_pickle=False)
    except OSError:  # missing or unreadable: the caller's OSError, as for the JSON
        raise
    except Exception as e:  # a damaged zip, or a pickle we refuse to run
        raise TracksError(npz_path, "clouds", f"not a readable .npz archive: {e}") from None
    if not hasattr(archive, "files"):  # a bare .npy array, not an archive
        raise TracksError(npz_path, "clouds", "expected an .npz archive of arrays named "
                          "'<frame>/<object id>', got a single array")
    with archive:
        for key in archive.files:
            match = _FRAME_KEY.fullmatch(key)
            if match is None:
                raise TracksError(npz_path, key, "array name is not '<frame>/<object id>'")
            k, oid = int(match.group(1)), match.group(2)
            if k >= frame_count:
                raise TracksError(npz_path, key, f"frame {k} out of range (the tracks have "
                                  f"{frame_count} frames)", frame=k)
            i = index.get(oid)
            if i is None:
                raise TracksError(npz_path, key, f"unknown object id {oid!r}", frame=k)
            try:
                points = archive[key]
            except Exception as e:  # e.g. an object array refused by allow_pickle=False
                raise TracksError(npz_path, key, f"unreadable array: {e}", frame=k) from None
            if not isinstance(points, np.ndarray):   # a member that is not a .npy
                raise TracksError(npz_path, key, "not a .npy array", frame=k)
            if points.ndim != 2 or points.shape[1] != 3 or points.dtype.kind not in "fiu":
                raise TracksError(npz_path, key, f"expected a (k, 3) float array, got "
                                  f"{points.dtype} of shape {points.shape}", frame=k)
            points = points.astype(float)
            if not np.isfinite(points).all():
                row = int(np.argwhere(~np.isfinite(points))[0][0])
                raise TracksError(npz_path, key, f"point {row} is not finite: "
                                  f"{points[row].tolist()}", frame=k)
            if not visible[k, i]:
                raise TracksError(npz_path, key, f"a cloud for {oid!r}, which has no box "
                                  f"in this frame (not visible)", frame=k)
            clouds[k][i] = _read_only(points)
    return clouds


# --- public entry points -----------------------------------------------------------------

def load_tracks(path: str | os.PathLike,
                clouds: str | os.PathLike | bool | None = None) -> Tracks:
    """Read and check an ``esec-tracks/1`` file.

    Args:
        path: the JSON file.
        clouds: the point-cloud ``.npz``; None reads ``<stem>.clouds.npz`` if it exists,
            False ignores any cloud file.

    Raises:
        TracksError: on the first broken rule, naming file, frame and field.
        OSError: when a file cannot be opened.
    """
    path = os.fspath(path)
    data = _read_json(path)
    fps, view, names, kinds = _parse_header(path, data)
    times, boxes, destroyed = _parse_frames(path, _required(path, data, "frames"), names)
    steps = (times[-1] - times[0]) * fps
    if steps > MAX_FRAMES:   # the replay steps at fps from the first frame to the last
        raise TracksError(path, "frames", f"{times[-1] - times[0]:g} s at {fps:g} fps is "
                          f"{steps:.3g} replay steps: at most {MAX_FRAMES} (about 9 hours "
                          "at 30 fps)")
    tracks = Tracks(path=path, fps=fps, view=view, names=names, kinds=kinds, times=times,
                    boxes=boxes, destroyed=destroyed)
    if clouds is None:
        clouds = default_clouds_path(path)
        if not os.path.exists(clouds):
            return tracks
    elif clouds is False:
        return tracks
    cloud_lists = _load_clouds(os.fspath(clouds), names, tracks.visible)
    return Tracks(path=path, fps=fps, view=view, names=names, kinds=kinds,
                  times=tracks.times, boxes=tracks.boxes, destroyed=tracks.destroyed,
                  clouds=cloud_lists)


def tracks_from_arrays(names, kinds, times, boxes, view: View = View(), fps: float = 30.0,
                       destroyed=None, path: str = "<memory>") -> Tracks:
    """Tracks from arrays (times (F,) s; boxes (F, n, 6) m, NaN rows = not visible).

    Checked like a file; for tests and for simulators that dump their own tracks.
    """
    return Tracks(path=path, fps=fps, view=view, names=tuple(names), kinds=tuple(kinds),
                  times=times, boxes=boxes, destroyed=destroyed)


def tracks_to_json(tracks: Tracks) -> dict:
    """An ``esec-tracks/1`` dict of the tracks (without clouds; those go in an .npz).

    Objects not visible in a frame are left out of its ``boxes``; ``destroyed`` lists every
    object destroyed by then. ``json.dump`` of it reads back with ``load_tracks``.
    """
    boxes = tracks.boxes.tolist()
    visible = tracks.visible.tolist()
    destroyed = tracks.destroyed.tolist()
    frames = []
    for k, t in enumerate(tracks.times.tolist()):
        frame = {"t": t, "boxes": {name: boxes[k][i] for i, name in enumerate(tracks.names)
                                   if visible[k][i]}}
        gone = [name for i, name in enumerate(tracks.names) if destroyed[k][i]]
        if gone:
            frame["destroyed"] = gone
        frames.append(frame)
    return {
        "format": FORMAT, "fps": tracks.fps, "units": UNITS,
        "view": {name: list(getattr(tracks.view, name)) for name in _VIEW_AXES},
        "objects": [{"id": n, "kind": k} for n, k in zip(tracks.names, tracks.kinds)],
        "frames": frames,
    }
