"""Reading, checking and writing ``esec-tracks/1`` files (esec_drake.perception.tracks_file)."""
from __future__ import annotations

import copy
import json
import math

import numpy as np
import pytest

from esec_drake.perception.observations import View
from esec_drake.perception.tracks_file import (
    Tracks,
    TracksError,
    default_clouds_path,
    load_tracks,
    tracks_from_arrays,
    tracks_to_json,
)

NAN = float("nan")
HAND_BOX = [0.1, 0.2, 0.5, 0.18, 0.28, 0.58]
TABLE_BOX = [-0.5, -0.5, -0.02, 0.5, 0.5, 0.0]
CUP_BOX = [0.0, 0.0, 0.0, 0.06, 0.06, 0.08]
LID_BOX = [0.2, 0.0, 0.0, 0.26, 0.06, 0.02]


def good_data() -> dict:
    """Five frames: the hand is seen in frames 0, 1 and 3; the cup is destroyed at 1."""
    # Through JSON: every box its own list, since tests mutate single boxes.
    return json.loads(json.dumps({
        "format": "esec-tracks/1", "fps": 10, "units": "m",
        "view": {"right": [1, 0, 0], "forward": [0, 1, 0], "up": [0, 0, 1]},
        "objects": [{"id": "hand", "kind": "hand"}, {"id": "table", "kind": "ground"},
                    {"id": "cup", "kind": "object"}, {"id": "lid", "kind": "object"}],
        "frames": [
            {"t": 0.0, "boxes": {"hand": HAND_BOX, "table": TABLE_BOX, "cup": CUP_BOX}},
            {"t": 0.1, "boxes": {"hand": HAND_BOX, "table": TABLE_BOX, "cup": CUP_BOX,
                                 "lid": LID_BOX}, "destroyed": ["cup"]},
            {"t": 0.2, "boxes": {"table": TABLE_BOX, "lid": LID_BOX}},
            {"t": 0.3, "boxes": {"hand": HAND_BOX, "table": TABLE_BOX}},
            {"t": 0.4, "boxes": {"table": TABLE_BOX}},
        ],
    }))


def write(tmp_path, data, name="walk.json"):
    path = tmp_path / name
    # json.dumps writes float NaN/inf as the non-JSON literals NaN/Infinity, on purpose.
    path.write_text(data if isinstance(data, str) else json.dumps(data))
    return path


def assert_error(error: TracksError, file, field: str, frame: int | None = None,
                 says: str = ""):
    """The one-line message names file, frame (only when given) and field, in order."""
    message = str(error)
    where = "" if frame is None else f"frame {frame}: "
    assert "\n" not in message
    assert message.startswith(f"{file}: {where}{field}: "), message
    assert says in message, message
    assert (error.file, error.frame, error.field) == (str(file), frame, field)


# --- a good file ---------------------------------------------------------------------


def test_good_file_reads_boxes_times_and_metadata(tmp_path):
    tracks = load_tracks(write(tmp_path, good_data()))
    assert tracks.names == ("hand", "table", "cup", "lid")
    assert tracks.kinds == ("hand", "ground", "object", "object")
    assert tracks.fps == 10.0
    assert tracks.view == View()
    np.testing.assert_allclose(tracks.times, [0.0, 0.1, 0.2, 0.3, 0.4])
    assert tracks.boxes.shape == (5, 4, 6)
    np.testing.assert_array_equal(tracks.boxes[0, 0], HAND_BOX)
    np.testing.assert_array_equal(tracks.boxes[1, 3], LID_BOX)
    assert tracks.clouds is None


def test_missing_objects_are_nan_rows_and_not_visible(tmp_path):
    tracks = load_tracks(write(tmp_path, good_data()))
    assert np.isnan(tracks.boxes[0, 3]).all()  # lid not yet seen
    assert np.isnan(tracks.boxes[2, 0]).all()  # hand gone in frame 2
    np.testing.assert_array_equal(tracks.visible[:, 0], [True, True, False, True, False])
    np.testing.assert_array_equal(tracks.visible[:, 1], [True] * 5)


def test_tot_runs_from_first_to_last_hand_frame(tmp_path):
    assert load_tracks(write(tmp_path, good_data())).tot == pytest.approx(0.3)


def test_destroyed_stays_destroyed_in_later_frames(tmp_path):
    tracks = load_tracks(write(tmp_path, good_data()))
    np.testing.assert_array_equal(tracks.destroyed[:, 2], [False, True, True, True, True])
    assert not tracks.destroyed[:, [0, 1, 3]].any()


def test_observations_of_one_frame(tmp_path):
    tracks = load_tracks(write(tmp_path, good_data()))
    obs = tracks.observations(2)
    assert (obs.t, obs.frame) == (pytest.approx(0.2), 2)
    assert obs.names == tracks.names and obs.kinds == tracks.kinds
    np.testing.assert_array_equal(obs.visible, [False, True, False, True])
    np.testing.assert_array_equal(obs.destroyed, [False, False, True, False])
    assert np.isnan(obs.boxes[0]).all()
    np.testing.assert_array_equal(obs.boxes[3], LID_BOX)
    assert obs.clouds is None
    with pytest.raises(IndexError):
        tracks.observations(5)


def test_arrays_are_read_only(tmp_path):
    tracks = load_tracks(write(tmp_path, good_data()))
    for array in (tracks.times, tracks.boxes, tracks.destroyed, tracks.visible,
                  tracks.observations(0).boxes):
        with pytest.raises(ValueError):
            array.flat[0] = 0


def test_frame_at_picks_last_frame_not_after_t(tmp_path):
    tracks = load_tracks(write(tmp_path, good_data()))
    assert tracks.frame_at(-1.0) == 0
    assert tracks.frame_at(0.0) == 0
    assert tracks.frame_at(0.15) == 1
    assert tracks.frame_at(0.2 - 1e-12) == 2  # within TIME_TOLERANCE
    assert tracks.frame_at(0.2 - 1e-6) == 1
    assert tracks.frame_at(99.0) == 4


def test_json_round_trip(tmp_path):
    first = load_tracks(write(tmp_path, good_data()))
    again = load_tracks(write(tmp_path, tracks_to_json(first), name="again.json"))
    for name in ("names", "kinds", "fps", "view"):
        assert getattr(again, name) == getattr(first, name)
    np.testing.assert_array_equal(again.times, first.times)
    np.testing.assert_array_equal(again.boxes, first.boxes)  # NaN == NaN here
    np.testing.assert_array_equal(again.destroyed, first.destroyed)
    # Missing objects stay missing in the written file.
    assert set(tracks_to_json(first)["frames"][2]["boxes"]) == {"table", "lid"}


def test_tracks_from_arrays_round_trips_through_a_file(tmp_path):
    boxes = np.full((3, 3, 6), np.nan)
    boxes[:, 0] = HAND_BOX
    boxes[:, 1] = TABLE_BOX
    boxes[1, 2] = CUP_BOX
    destroyed = np.zeros((3, 3), dtype=bool)
    destroyed[1, 2] = True
    view = View(right=(0.0, -1.0, 0.0), forward=(1.0, 0.0, 0.0), up=(0.0, 0.0, 1.0))
    made = tracks_from_arrays(["h", "g", "c"], ["hand", "ground", "object"],
                              [1.0, 1.5, 2.0], boxes, view=view, fps=2.0,
                              destroyed=destroyed)
    assert made.path == "<memory>"
    np.testing.assert_array_equal(made.destroyed[:, 2], [False, True, True])
    read = load_tracks(write(tmp_path, tracks_to_json(made)))
    np.testing.assert_array_equal(read.boxes, made.boxes)
    np.testing.assert_array_equal(read.destroyed, made.destroyed)
    assert read.view == view and read.fps == 2.0 and read.tot == pytest.approx(1.0)
    boxes[0, 0, 0] = 99.0  # the tracks hold their own copy
    assert made.boxes[0, 0, 0] == HAND_BOX[0]


def test_path_like_and_extra_keys_are_accepted(tmp_path):
    data = good_data()
    data["comment"] = "recorded with a phone"
    data["frames"][0]["image"] = "0000.png"
    assert load_tracks(write(tmp_path, data)).frame_count == 5


# --- clouds --------------------------------------------------------------------------


def cup_points():
    return np.array([[0.01, 0.01, 0.0], [0.05, 0.05, 0.08], [0.03, 0.02, 0.04]])


def test_clouds_beside_the_file_are_read(tmp_path):
    path = write(tmp_path, good_data())
    assert default_clouds_path(path) == str(tmp_path / "walk.clouds.npz")
    np.savez(tmp_path / "walk.clouds.npz",
             **{"0/cup": cup_points(), "1/cup": cup_points(), "1/lid": np.zeros((0, 3))})
    tracks = load_tracks(path)
    assert len(tracks.clouds) == 5 and all(len(c) == 4 for c in tracks.clouds)
    np.testing.assert_array_equal(tracks.clouds[0][2], cup_points())
    assert tracks.clouds[0][0] is None and tracks.clouds[1][3].shape == (0, 3)
    obs = tracks.observations(1)
    assert obs.clouds[0] is None
    np.testing.assert_array_equal(obs.clouds[2], cup_points())
    assert tracks.observations(3).clouds is None  # no cloud in frame 3 at all


def test_explicit_clouds_path_and_opting_out(tmp_path):
    path = write(tmp_path, good_data())
    np.savez(tmp_path / "elsewhere.npz", **{"3/hand": np.ones((2, 3), dtype=np.float32)})
    tracks = load_tracks(path, clouds=tmp_path / "elsewhere.npz")
    assert tracks.clouds[3][0].dtype == float
    np.savez(tmp_path / "walk.clouds.npz", **{"0/cup": cup_points()})
    assert load_tracks(path, clouds=False).clouds is None


BAD_CLOUDS = [
    # (name, arrays, frame in message, field in message, words)
    ("key without frame", {"cup": cup_points()}, None, "cup", "'<frame>/<object id>'"),
    ("key frame not a number", {"x/cup": cup_points()}, None, "x/cup", "'<frame>/<object id>'"),
    ("frame out of range", {"5/cup": cup_points()}, 5, "5/cup", "out of range"),
    ("unknown id", {"0/ghost": cup_points()}, 0, "0/ghost", "unknown object id 'ghost'"),
    ("two columns", {"0/cup": np.zeros((4, 2))}, 0, "0/cup", "(k, 3)"),
    ("one dimension", {"0/cup": np.zeros(3)}, 0, "0/cup", "(k, 3)"),
    ("strings", {"0/cup": np.array([["a", "b", "c"]])}, 0, "0/cup", "(k, 3)"),
    ("nan point", {"0/cup": np.array([[0, 0, 0], [0, np.nan, 0]])}, 0, "0/cup",
     "point 1 is not finite"),
    ("cloud of invisible object", {"0/lid": cup_points()}, 0, "0/lid", "not visible"),
]


@pytest.mark.parametrize("arrays, frame, field, says",
                         [case[1:] for case in BAD_CLOUDS], ids=[c[0] for c in BAD_CLOUDS])
def test_bad_clouds(tmp_path, arrays, frame, field, says):
    path = write(tmp_path, good_data())
    npz = tmp_path / "walk.clouds.npz"
    np.savez(npz, **arrays)
    with pytest.raises(TracksError) as caught:
        load_tracks(path)
    assert_error(caught.value, npz, field, frame, says)


def test_more_frames_or_objects_than_the_limits(tmp_path, monkeypatch):
    import esec_drake.perception.tracks_file as tracks_file
    path = write(tmp_path, good_data())
    monkeypatch.setattr(tracks_file, "MAX_FRAMES", 1)
    with pytest.raises(TracksError) as caught:
        load_tracks(path)
    assert_error(caught.value, path, "frames", None, "at most 1")
    monkeypatch.setattr(tracks_file, "MAX_FRAMES", 10**6)
    monkeypatch.setattr(tracks_file, "MAX_OBJECTS", 2)
    with pytest.raises(TracksError) as caught:
        load_tracks(path)
    assert_error(caught.value, path, "objects", None, "at most 2")


def test_a_directory_as_the_tracks_or_the_clouds_file(tmp_path):
    with pytest.raises(TracksError) as caught:
        load_tracks(tmp_path)
    assert_error(caught.value, tmp_path, "file", None, "is a directory")
    path = write(tmp_path, good_data())
    (tmp_path / "walk.clouds.npz").mkdir()
    with pytest.raises(TracksError) as caught:
        load_tracks(path)
    assert_error(caught.value, tmp_path / "walk.clouds.npz", "clouds", None, "is a directory")


def test_clouds_file_not_an_archive(tmp_path):
    path = write(tmp_path, good_data())
    npz = tmp_path / "walk.clouds.npz"
    npz.write_text("not a zip")
    with pytest.raises(TracksError) as caught:
        load_tracks(path)
    assert_error(caught.value, npz, "clouds", None, "not an .npz archive")
    assert "pickle" not in str(caught.value)
    np.save(tmp_path / "single.npy", cup_points())
    with pytest.raises(TracksError) as caught:
        load_tracks(path, clouds=tmp_path / "single.npy")
    assert_error(caught.value, tmp_path / "single.npy", "clouds", None, "single array")


# --- bad files -----------------------------------------------------------------------


def setter(*keys_and_value):
    """A mutation that sets data[k0][k1]... = value (a value of `DELETE` deletes)."""
    *keys, value = keys_and_value

    def mutate(data):
        node = data
        for key in keys[:-1]:
            node = node[key]
        if value is DELETE:
            del node[keys[-1]]
        else:
            node[keys[-1]] = copy.deepcopy(value)
    return mutate


DELETE = object()


def two_hands(data):
    data["objects"][3]["kind"] = "hand"


def lose_the_hand(data):
    for frame in data["frames"]:
        frame["boxes"].pop("hand", None)


BAD_FILES = [
    # (name, mutation, frame in message, field in message, words in message)
    ("only unknown keys", lambda d: d.clear() or d.update(x=[1]), None, "format", "missing"),
    ("format missing", setter("format", DELETE), None, "format", "missing"),
    ("format wrong", setter("format", "x"), None, "format",
     "expected 'esec-tracks/1', got 'x'"),
    ("units cm", setter("units", "cm"), None, "units", "expected 'm' (metres), got 'cm'"),
    ("units missing", setter("units", DELETE), None, "units", "missing"),
    ("fps zero", setter("fps", 0), None, "fps", "positive finite number, got 0"),
    ("fps negative", setter("fps", -30), None, "fps", "positive"),
    ("fps string", setter("fps", "30"), None, "fps", "got '30'"),
    ("fps bool", setter("fps", True), None, "fps", "got True"),
    ("fps Infinity", setter("fps", math.inf), None, "fps", "got inf"),
    ("fps NaN", setter("fps", NAN), None, "fps", "got nan"),
    ("fps missing", setter("fps", DELETE), None, "fps", "missing"),
    ("view not an object", setter("view", [1, 0, 0]), None, "view", "expected an object"),
    ("view axis missing", setter("view", "up", DELETE), None, "view.up", "missing"),
    ("view axis two numbers", setter("view", "right", [1, 0]), None, "view.right",
     "3 finite numbers"),
    ("view axis string", setter("view", "up", ["0", 0, 1]), None, "view.up",
     "3 finite numbers"),
    ("view axis NaN", setter("view", "forward", [0, NAN, 0]), None, "view.forward",
     "3 finite numbers"),
    ("view axis not unit", setter("view", "right", [1, 1, 0]), None, "view.right",
     "unit vector"),
    ("view axis barely not unit", setter("view", "up", [0, 0, 1 + 1e-5]), None, "view.up",
     "unit vector"),
    ("view axes not orthogonal", setter("view", "forward", [0.6, 0.8, 0]), None, "view",
     "right and forward are not orthogonal"),
    ("objects missing", setter("objects", DELETE), None, "objects", "missing"),
    ("objects empty", setter("objects", []), None, "objects", "non-empty list"),
    ("objects not a list", setter("objects", {"id": "hand"}), None, "objects",
     "non-empty list"),
    ("object not an object", setter("objects", 2, "cup"), None, "objects[2]",
     "expected an object"),
    ("object id missing", setter("objects", 2, "id", DELETE), None, "objects[2].id", "missing"),
    ("object id not a string", setter("objects", 2, "id", 7), None, "objects[2].id",
     "non-empty string, got 7"),
    ("object kind missing", setter("objects", 2, "kind", DELETE), None, "objects[2].kind",
     "missing"),
    ("object kind unknown", setter("objects", 2, "kind", "robot"), None, "objects[2].kind",
     "got 'robot'"),
    ("duplicate id", setter("objects", 3, "id", "cup"), None, "objects[3].id",
     "duplicate id 'cup'"),
    ("no hand", setter("objects", 0, "kind", "object"), None, "objects",
     "exactly one object of kind 'hand', got 0"),
    ("two hands", two_hands, None, "objects", "kind 'hand', got 2 ('hand', 'lid')"),
    ("no ground", setter("objects", 1, "kind", "object"), None, "objects",
     "exactly one object of kind 'ground', got 0"),
    ("two grounds", setter("objects", 2, "kind", "ground"), None, "objects",
     "kind 'ground', got 2"),
    ("frames missing", setter("frames", DELETE), None, "frames", "missing"),
    ("frames empty", setter("frames", []), None, "frames", "non-empty list"),
    ("frame not an object", setter("frames", 2, [0.2]), 2, "frames[2]", "expected an object"),
    ("t missing", setter("frames", 3, "t", DELETE), 3, "frames[3].t", "missing"),
    ("t string", setter("frames", 3, "t", "0.3"), 3, "frames[3].t", "finite number"),
    ("t bool", setter("frames", 0, "t", False), 0, "frames[0].t", "finite number"),
    ("t NaN", setter("frames", 3, "t", NAN), 3, "frames[3].t", "finite number, got nan"),
    ("t Infinity", setter("frames", 4, "t", math.inf), 4, "frames[4].t", "got inf"),
    ("t repeated", setter("frames", 3, "t", 0.2), 3, "frames[3].t", "strictly increase"),
    ("t going back", setter("frames", 2, "t", 0.05), 2, "frames[2].t", "not after frames[1].t"),
    ("boxes missing", setter("frames", 1, "boxes", DELETE), 1, "frames[1].boxes", "missing"),
    ("boxes a list", setter("frames", 1, "boxes", [HAND_BOX]), 1, "frames[1].boxes",
     "expected an object mapping"),
    ("unknown box id", setter("frames", 2, "boxes", "ghost", CUP_BOX), 2,
     "frames[2].boxes.ghost", "unknown object id"),
    ("box of five numbers", setter("frames", 3, "boxes", "table", [0, 0, 0, 1, 1]), 3,
     "frames[3].boxes.table", "list of 6 numbers"),
    ("box of seven numbers", setter("frames", 3, "boxes", "table", [0] * 7), 3,
     "frames[3].boxes.table", "list of 6 numbers"),
    ("box a string", setter("frames", 0, "boxes", "cup", "0 0 0 1 1 1"), 0,
     "frames[0].boxes.cup", "list of 6 numbers"),
    ("box an object", setter("frames", 0, "boxes", "cup", {"min": [0, 0, 0]}), 0,
     "frames[0].boxes.cup", "list of 6 numbers"),
    ("box element string", setter("frames", 1, "boxes", "lid", 4, "0.3"), 1,
     "frames[1].boxes.lid[4]", "expected a number, got '0.3'"),
    ("box element bool", setter("frames", 1, "boxes", "lid", 0, True), 1,
     "frames[1].boxes.lid[0]", "expected a number, got True"),
    ("box element null", setter("frames", 1, "boxes", "lid", 2, None), 1,
     "frames[1].boxes.lid[2]", "expected a number, got None"),
    ("box element NaN", setter("frames", 3, "boxes", "hand", 5, NAN), 3,
     "frames[3].boxes.hand[5]", "finite number, got nan"),
    ("box element Infinity", setter("frames", 3, "boxes", "hand", 1, -math.inf), 3,
     "frames[3].boxes.hand[1]", "finite number, got -inf"),
    ("box element beyond float", setter("frames", 3, "boxes", "hand", 1, 10 ** 400), 3,
     "frames[3].boxes.hand[1]", "finite number"),
    ("box min above max", setter("frames", 4, "boxes", "table", [0, 0.5, 0, 1, 0.4, 1]), 4,
     "frames[4].boxes.table", "min > max on axis y (ymin = 0.5 > ymax = 0.4)"),
    ("hand never appears", lose_the_hand, None, "frames", "the hand 'hand' has a box in no frame"),
    ("destroyed not a list", setter("frames", 2, "destroyed", "cup"), 2,
     "frames[2].destroyed", "list of object ids"),
    ("destroyed unknown id", setter("frames", 2, "destroyed", ["cup", "ghost"]), 2,
     "frames[2].destroyed[1]", "unknown object id 'ghost'"),
    ("destroyed not a string", setter("frames", 2, "destroyed", [3]), 2,
     "frames[2].destroyed[0]", "unknown object id 3"),
]


@pytest.mark.parametrize("mutate, frame, field, says", [case[1:] for case in BAD_FILES],
                         ids=[case[0] for case in BAD_FILES])
def test_bad_file(tmp_path, mutate, frame, field, says):
    data = good_data()
    mutate(data)
    path = write(tmp_path, data)
    with pytest.raises(TracksError) as caught:
        load_tracks(path)
    assert_error(caught.value, path, field, frame, says)


BAD_TEXT = [
    ("not json", '{"format": "esec-tracks/1",\n  "fps": }', "line 2 column 10"),
    ("empty", "", "line 1 column 1"),
    ("top level a list", "[1, 2]", "expected an object at the top level, got list"),
    ("duplicate box key", json.dumps(good_data()).replace(
        '"cup": [0.0, 0.0, 0.0', '"cup": [0.0, 0.0, 0.0, 1, 1, 1], "cup": [0.0, 0.0, 0.0', 1),
     "duplicate key 'cup'"),
]


@pytest.mark.parametrize("text, says", [case[1:] for case in BAD_TEXT],
                         ids=[case[0] for case in BAD_TEXT])
def test_bad_json_text(tmp_path, text, says):
    path = write(tmp_path, text)
    with pytest.raises(TracksError) as caught:
        load_tracks(path)
    assert_error(caught.value, path, "json", None, says)


def test_not_utf8(tmp_path):
    path = tmp_path / "walk.json"
    path.write_bytes(b'{"format": "\xff\xfe\xfa"}')
    with pytest.raises(TracksError) as caught:
        load_tracks(path)
    assert_error(caught.value, path, "json", None, "not valid JSON")


def test_error_message_example_form():
    error = TracksError("tracks.json", "format", "expected 'esec-tracks/1', got 'x'")
    assert str(error) == "tracks.json: format: expected 'esec-tracks/1', got 'x'"
    assert isinstance(error, ValueError)
    framed = TracksError("tracks.json", "frames[3].boxes.cup[2]", "bad\nthing", frame=3)
    assert str(framed) == "tracks.json: frame 3: frames[3].boxes.cup[2]: bad\\nthing"


def test_missing_file_is_an_os_error(tmp_path):
    with pytest.raises(FileNotFoundError):
        load_tracks(tmp_path / "nowhere.json")


# --- arrays that break the contract ---------------------------------------------------


def array_case(**change):
    boxes = np.full((2, 3, 6), np.nan)
    boxes[:, 0] = HAND_BOX
    boxes[:, 1] = TABLE_BOX
    args = dict(names=["h", "g", "c"], kinds=["hand", "ground", "object"],
                times=[0.0, 0.5], boxes=boxes)
    args.update(change)
    return args


def partly_nan():
    boxes = array_case()["boxes"].copy()
    boxes[1, 2] = [0, 0, 0, np.nan, 1, 1]
    return boxes


def with_inf():
    boxes = array_case()["boxes"].copy()
    boxes[0, 1, 0] = -np.inf
    return boxes


BAD_ARRAYS = [
    ("boxes wrong shape", dict(boxes=np.zeros((2, 3, 4))), None, "boxes", "expected shape"),
    ("box partly NaN", dict(boxes=partly_nan()), 1, "frames[1].boxes.c", "6 finite numbers"),
    ("box with inf", dict(boxes=with_inf()), 0, "frames[0].boxes.g", "6 finite numbers"),
    ("no frames", dict(times=[], boxes=np.zeros((0, 3, 6))), None, "frames",
     "at least one frame"),
    ("times not increasing", dict(times=[0.5, 0.5]), 1, "frames[1].t", "strictly increase"),
    ("kinds short", dict(kinds=["hand", "ground"]), None, "objects", "3 names but 2 kinds"),
    ("destroyed wrong shape", dict(destroyed=np.zeros((2, 2), dtype=bool)), None,
     "destroyed", "shape (2, 3)"),
    ("destroyed not bool", dict(destroyed=np.zeros((2, 3))), None, "destroyed", "bool"),
    ("fps zero", dict(fps=0.0), None, "fps", "positive"),
    ("view not unit", dict(view=View(right=(2.0, 0.0, 0.0))), None, "view.right",
     "unit vector"),
    ("view not orthogonal", dict(view=View(up=(0.0, 1.0, 0.0))), None, "view",
     "forward and up are not orthogonal"),
]


@pytest.mark.parametrize("change, frame, field, says", [case[1:] for case in BAD_ARRAYS],
                         ids=[case[0] for case in BAD_ARRAYS])
def test_bad_arrays(change, frame, field, says):
    with pytest.raises(TracksError) as caught:
        tracks_from_arrays(**array_case(**change))
    assert_error(caught.value, "<memory>", field, frame, says)


def test_tracks_constructor_checks_too():
    args = array_case()
    with pytest.raises(TracksError, match="objects: expected exactly one object of kind"):
        Tracks(path="<memory>", fps=30.0, view=View(), names=("h", "g", "c"),
               kinds=("object", "ground", "object"), times=args["times"],
               boxes=args["boxes"], destroyed=None)


def test_view_axes_given_as_arrays_are_stored_as_tuples():
    view = View(right=np.array([0.0, 1.0, 0.0]), forward=np.array([-1.0, 0.0, 0.0]))
    tracks = tracks_from_arrays(view=view, **array_case())
    assert tracks.view == View(right=(0.0, 1.0, 0.0), forward=(-1.0, 0.0, 0.0))
