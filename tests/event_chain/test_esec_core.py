"""Roles, cells and columns of the event chain built by esec_drake.event_chain.esec_core.

The relation frames are written by hand (no geometry): ``frame(k, touching=...)`` is
frame k at 30 fps with the given pairs touching, every SSR "Ab" and every DSR "S" unless
overridden. With the default parameters a change must persist 6 frames (flicker_time
0.2 s), changes within 2 frames (merge_window 0.07 s) share a column, a DSR stop is dated
10 frames back (dsr_window) and a column is made 19 frames after its first change.
"""
from __future__ import annotations

import json

import numpy as np
import pytest

from esec_drake.event_chain import esec_core
from esec_drake.event_chain.port_types import PAIRS, ROLES, Esec, EsecColumn, RelationFrame
from esec_drake.event_chain.relation_params import RelationParams

FPS = 30.0
PARAMS = RelationParams()
assert (PARAMS.flicker_time, PARAMS.merge_window, PARAMS.dsr_window) == (0.2, 0.07, 10 / 30)
DELAY = 19  # frames from a column's first change to the column (0.07 + 0.2 + 1/3 s)
NAMES = ("hand", "table", "cube", "box", "lid", "ball")
KINDS = ("hand", "ground", "object", "object", "object", "object")
ROW = {p: i for i, p in enumerate(PAIRS)}  # "H,1" -> 0, ... "3,G" -> 9


def frame(k, touching=(), hidden=(), destroyed=(), ssr=None, dsr=None, fps=FPS,
          names=NAMES, kinds=KINDS, moved=None) -> RelationFrame:
    """Frame k (t = k / fps). ``touching``: pairs of names; ``ssr``: {(a, b): value} sets
    ssr[a, b] only; ``dsr``: {(a, b): value} sets both orders; ``moved``: the names of the
    objects moving (None: not known, as in every frame written before hits were seen)."""
    n = len(names)
    ix = {m: i for i, m in enumerate(names)}
    touch = np.zeros((n, n), bool)
    for a, b in touching:
        touch[ix[a], ix[b]] = touch[ix[b], ix[a]] = True
    s = np.full((n, n), "Ab", object)
    d = np.full((n, n), "S", object)
    np.fill_diagonal(s, "")
    np.fill_diagonal(d, "")
    for (a, b), v in (ssr or {}).items():
        s[ix[a], ix[b]] = v
    for (a, b), v in (dsr or {}).items():
        d[ix[a], ix[b]] = d[ix[b], ix[a]] = v
    visible = np.array([m not in hidden for m in names])
    gone = np.array([m in destroyed for m in names])
    moving = None if moved is None else np.array([m in moved for m in names])
    return RelationFrame(k / fps, k, tuple(names), tuple(kinds), visible, gone, touch, s, d,
                         moving)


def run(frames) -> esec_core.ChainState:
    state = esec_core.initial_state(NAMES, KINDS)
    for f in frames:
        state = esec_core.step(state, f, PARAMS)
    return state


def encode_frames(frames, params: RelationParams = PARAMS) -> Esec:
    """The chain of a sequence of relation frames, offline: esec_core.step once per frame
    from the first frame's objects, then the final chain (what EsecAccumulator does)."""
    frames = list(frames)
    state = esec_core.initial_state(frames[0].names, frames[0].kinds)
    for f in frames:
        state = esec_core.step(state, f, params)
    return esec_core.to_esec(state, flush=True, params=params)


def encode(make, count) -> Esec:
    return encode_frames([make(k) for k in range(count)])


def cell(column: EsecColumn, pair: str) -> tuple[str, str, str]:
    i = ROW[pair]
    return column.tn[i], column.ssr[i], column.dsr[i]


def at(esec: Esec, k: int) -> EsecColumn:
    """The column whose onset is frame k."""
    matches = [c for c in esec.columns if c.frame == k]
    assert len(matches) == 1, [c.frame for c in esec.columns]
    return matches[0]


ON_TABLE = {("cube", "table"), ("box", "table"), ("lid", "table"), ("ball", "table")}


def put_on_top(k):
    """Grasp the cube at 1 s, lift it at 2 s, set it on the box at 3 s, release at 4 s."""
    t = set(ON_TABLE)
    if 30 <= k < 120:
        t.add(("hand", "cube"))
    if k >= 60:
        t.discard(("cube", "table"))
    if k >= 90:
        t.add(("cube", "box"))
    return frame(k, t)


def take_down(k):
    """The cube sits on the box; grasped at 1 s, lifted off at 2 s, set on the table at
    3 s, released at 4 s."""
    t = {("box", "table"), ("lid", "table"), ("ball", "table")}
    if 30 <= k < 120:
        t.add(("hand", "cube"))
    if k < 60:
        t.add(("cube", "box"))
    if k >= 90:
        t.add(("cube", "table"))
    return frame(k, t)


# ---------------------------------------------------------------------------- roles


def test_role_1_is_the_first_object_the_hand_touches():
    def make(k):
        t = set(ON_TABLE)
        if 30 <= k < 60:
            t.add(("hand", "cube"))
        if 90 <= k < 120:
            t.add(("hand", "box"))  # touched by the hand later: no role (not a 1 relation)
        return frame(k, t)

    esec = encode(make, 150)
    assert esec.roles == {"H": "hand", "1": "cube", "2": None, "3": None, "G": "table"}


def test_a_hand_touch_shorter_than_flicker_time_assigns_nothing():
    def make(k):
        t = set(ON_TABLE)
        if 20 <= k < 25:  # 5 frames, 1/6 s
            t.add(("hand", "box"))
        if 60 <= k < 90:
            t.add(("hand", "cube"))
        return frame(k, t)

    state = run(make(k) for k in range(50))
    assert esec_core.to_esec(state).roles["1"] is None
    esec = encode(make, 120)
    assert esec.roles["1"] == "cube"
    assert esec.roles["2"] is None  # the box was touched only by the hand, and briefly
    assert all(cell(c, "H,2") == ("U", "U", "U") for c in esec.columns)


def test_role_2_starts_touching_1_put_on_top():
    esec = encode(put_on_top, 150)
    assert esec.roles == {"H": "hand", "1": "cube", "2": "box", "3": None, "G": "table"}
    c = at(esec, 90)
    assert c.t == pytest.approx(3.0)
    assert cell(c, "1,2")[0] == "T" and cell(c, "H,2")[0] == "N" and cell(c, "2,G")[0] == "T"
    before = [col for col in esec.columns if col.frame < 90]
    assert before and all(cell(col, "1,2") == ("U", "U", "U") for col in before)


def test_role_2_stops_touching_1_take_down():
    esec = encode(take_down, 150)
    assert esec.roles == {"H": "hand", "1": "cube", "2": "box", "3": None, "G": "table"}
    c = at(esec, 60)  # back-dated to the lift, not the confirmation at frame 66
    assert c.t == pytest.approx(2.0)
    assert [cell(c, p)[0] for p in ("H,1", "H,2", "1,2", "1,G", "2,G")] == ["T", "N", "N", "N", "T"]
    # Before the cube left the box, the box had no role: its rows were U.
    assert cell(at(esec, 30), "1,2") == ("U", "U", "U")
    assert cell(at(esec, 30), "1,G")[0] == "N"


def test_role_3_is_the_next_object_to_come_into_contact_with_1_or_2():
    def make(k):
        t = {("cube", "table"), ("box", "table"), ("lid", "box"), ("ball", "table")}
        if 30 <= k < 120:
            t.add(("hand", "cube"))
        if k >= 60:
            t.discard(("cube", "table"))
        if k >= 90:
            t.add(("cube", "box"))  # 2 = box; the lid already lies on it: not 3
        if k >= 130:
            t.discard(("lid", "box"))  # parting from 2 is not "coming into contact"
            t.add(("lid", "table"))
        if k >= 160:
            t.add(("ball", "box"))  # comes into contact with 2: role 3
        return frame(k, t)

    state = run(make(k) for k in range(155))
    assert esec_core.to_esec(state).roles["3"] is None
    esec = encode(make, 200)
    assert esec.roles == {"H": "hand", "1": "cube", "2": "box", "3": "ball", "G": "table"}
    c = at(esec, 160)
    assert c.t == pytest.approx(160 / 30)
    assert [cell(c, p)[0] for p in ("H,3", "1,3", "2,3", "3,G")] == ["N", "N", "T", "T"]
    assert all(cell(col, "2,3") == ("U", "U", "U") for col in esec.columns if col.frame < 160)


def test_role_3_touching_1_and_not_before_2_exists():
    def make(k):
        t = set(ON_TABLE)
        if k >= 30:
            t.add(("hand", "cube"))
        if k >= 60:
            t.add(("cube", "box"))  # first change with 1: role 2, not 3
        if k >= 90:
            t.add(("cube", "lid"))  # then a further object touches 1: role 3
        return frame(k, t)

    esec = encode(make, 120)
    assert (esec.roles["2"], esec.roles["3"]) == ("box", "lid")
    assert cell(at(esec, 90), "1,3")[0] == "T"


def test_ground_and_hand_never_get_roles_1_to_3():
    def make(k):
        t = set(ON_TABLE)
        if 15 <= k < 45:
            t.add(("hand", "table"))  # the hand touches the ground first: no role 1
        if 60 <= k < 120:
            t.add(("hand", "cube"))
        if k >= 90:
            t.discard(("cube", "table"))  # 1 leaves the ground: the ground is not 2
        if k >= 150:
            t.add(("hand", "ball"))  # the hand lets go of 1 (k = 120) and touches more
        return frame(k, t)

    esec = encode(make, 200)
    assert esec.roles == {"H": "hand", "1": "cube", "2": None, "3": None, "G": "table"}


def test_a_distractor_never_touched_keeps_its_rows_U():
    def make(k):
        # The ball is near everything and its relations change, but nothing touches it.
        ssr = {("ball", "cube"): "Ar", ("cube", "ball"): "Ar"} if k >= 100 else None
        dsr = {("ball", "hand"): "GC"} if 100 <= k < 130 else None
        return frame(k, _pairs(put_on_top(k)), ssr=ssr, dsr=dsr,
                     hidden=("ball",) if 130 <= k < 140 else ())

    esec = encode(make, 180)
    assert esec.roles["3"] is None
    rows = [p for p in PAIRS if "3" in p.split(",")]
    assert rows == ["H,3", "1,3", "2,3", "3,G"]
    for c in esec.columns:
        for p in rows:
            assert cell(c, p) == ("U", "U", "U")


def _pairs(f: RelationFrame):
    """The touching pairs of a frame, as names."""
    return {(f.names[a], f.names[b]) for a, b in zip(*np.nonzero(np.triu(f.touching, 1)))}


def test_roles_are_named_in_to_esec():
    state = run(put_on_top(k) for k in range(20))
    assert esec_core.to_esec(state).roles == {"H": "hand", "1": None, "2": None, "3": None,
                                               "G": "table"}
    state = run(put_on_top(k) for k in range(150))
    esec = esec_core.to_esec(state)
    assert list(esec.roles) == list(ROLES)
    assert esec.roles == {"H": "hand", "1": "cube", "2": "box", "3": None, "G": "table"}
    assert esec.tot == pytest.approx(149 / 30)  # the hand's time in view so far


def test_initial_state_needs_one_hand_and_one_ground():
    with pytest.raises(ValueError):
        esec_core.initial_state(("a", "b"), ("object", "ground"))
    with pytest.raises(ValueError):
        esec_core.initial_state(("a", "b", "c"), ("hand", "ground", "ground"))
    state = esec_core.initial_state(NAMES, KINDS)
    other = frame(0, names=NAMES[:3], kinds=KINDS[:3])
    with pytest.raises(ValueError):
        esec_core.step(state, other, PARAMS)


# ---------------------------------------------------------------------------- cells


def test_cells_are_U_before_their_roles_exist():
    esec = encode(put_on_top, 150)
    first = esec.columns[0]
    for p in PAIRS:
        assert cell(first, p) == (("N", "Ab", "S") if p == "H,G" else ("U", "U", "U"))
    c1 = at(esec, 30)  # role 1 exists, 2 and 3 do not
    for p in PAIRS:
        if "2" in p.split(",") or "3" in p.split(","):
            assert cell(c1, p) == ("U", "U", "U")
        else:
            assert "U" not in cell(c1, p)


def test_cells_are_T_or_N_then_ssr_then_dsr_in_pair_order():
    ssr = {("hand", "cube"): "Ab", ("cube", "hand"): "Be", ("hand", "table"): "Ab",
           ("table", "hand"): "Be", ("cube", "table"): "To", ("table", "cube"): "Bo"}

    def make(k):
        t = {("cube", "table")}
        if k >= 30:
            t.add(("hand", "cube"))
        dsr = {("hand", "cube"): "HT", ("cube", "table"): "HT", ("hand", "table"): "S"}
        return frame(k, t, ssr=ssr, dsr=dsr)

    esec = encode(make, 60)
    c = esec.columns[-1]
    assert cell(c, "H,1") == ("T", "Ab", "HT")  # ssr[hand, cube], not ssr[cube, hand]
    assert cell(c, "H,G") == ("N", "Ab", "S")
    assert cell(c, "1,G") == ("T", "To", "HT")  # ssr[cube, table]
    assert len(c.tn) == len(c.ssr) == len(c.dsr) == 10


def test_cells_read_A_while_a_seen_role_object_is_hidden():
    def make(k):
        t = {("cube", "table")}
        if k >= 30:
            t.add(("hand", "cube"))
        return frame(k, t, hidden=("cube",) if 60 <= k < 90 else ())

    esec = encode(make, 130)
    hidden = at(esec, 60)
    assert cell(hidden, "H,1") == ("A", "A", "A")
    assert cell(hidden, "1,G") == ("A", "A", "A")
    assert cell(hidden, "H,G") == ("N", "Ab", "S")
    assert cell(hidden, "1,2") == ("U", "U", "U")  # no role 2 yet: still U
    back = at(esec, 90)
    assert cell(back, "H,1") == ("T", "Ab", "S") and cell(back, "1,G") == ("T", "Ab", "S")
    assert [c.frame for c in esec.columns] == [0, 30, 60, 90]


def test_cells_read_X_once_a_role_object_is_destroyed():
    def make(k):
        t = {("cube", "table")}
        if k >= 30:
            t.add(("hand", "cube"))
        gone = ("cube",) if k >= 60 else ()
        return frame(k, t, destroyed=gone, hidden=("cube",) if k >= 80 else ())

    esec = encode(make, 120)
    assert [c.frame for c in esec.columns] == [0, 30, 60]  # hidden after X: still X
    c = esec.columns[-1]
    assert cell(c, "H,1") == ("X", "X", "X") and cell(c, "1,G") == ("X", "X", "X")
    assert cell(c, "H,G") == ("N", "Ab", "S")


# ---------------------------------------------------------------------------- columns


def test_first_column_at_the_hands_first_frame():
    def make(k):
        return frame(k, ON_TABLE, hidden=("hand",) if k < 20 else ())

    state = run(make(k) for k in range(20 + DELAY))
    assert state.columns == ()  # no later change could yet join the first column
    state = esec_core.step(state, make(20 + DELAY), PARAMS)
    assert len(state.columns) == 1
    c = state.columns[0]
    assert (c.t, c.frame) == (pytest.approx(20 / 30), 20)
    assert len(c.tn) == len(c.ssr) == len(c.dsr) == 10


def test_frames_without_the_hand_are_skipped():
    state = run(put_on_top(k) for k in range(40))
    f = frame(40, {("hand", "cube"), ("cube", "box")}, hidden=("hand",))
    assert esec_core.step(state, f, PARAMS).cells.value == state.cells.value

    def gappy(k):
        # The hand is away during 2-3 s and again after 5 s; while it is away the cube
        # and the box touch (a change the chain must not see).
        if 60 <= k < 90 or k >= 150:
            return frame(k, ON_TABLE | {("cube", "box")}, hidden=("hand",))
        return frame(k, ON_TABLE | ({("hand", "cube")} if k >= 30 else set()))

    esec = encode(gappy, 180)
    without = encode_frames(
        [gappy(k) for k in range(180) if not (60 <= k < 90 or k >= 150)], PARAMS)
    assert esec == without
    assert esec.roles["2"] is None
    assert esec.tot == pytest.approx(149 / 30)


def test_time_passes_while_the_hand_is_away():
    """A change seen before the hand left is put into its column while the hand is away."""
    def make(k):
        return frame(k, ON_TABLE | ({("hand", "table")} if k >= 30 else set()),
                     hidden=("hand",) if k >= 40 else ())

    state = run(make(k) for k in range(30 + DELAY + 1))
    assert [c.frame for c in state.columns] == [0, 30]


def test_tot_is_the_hands_last_minus_first_visible_time():
    def make(k):
        return frame(k, ON_TABLE, hidden=("hand",) if k < 10 or k > 100 else ())

    assert encode(make, 130).tot == pytest.approx((100 - 10) / 30)


def test_a_persisting_change_makes_a_column_stamped_at_its_onset():
    def make(k):
        return frame(k, ON_TABLE, ssr={("hand", "table"): "To"} if k >= 30 else None)

    state = run(make(k) for k in range(30 + DELAY))
    assert len(state.columns) == 1
    state = esec_core.step(state, make(30 + DELAY), PARAMS)
    assert len(state.columns) == 2
    c = state.columns[1]
    assert (c.t, c.frame) == (pytest.approx(1.0), 30)
    assert cell(c, "H,G") == ("N", "To", "S")


def test_touching_and_static_changes_make_columns_dynamic_ones_alone_mostly_do_not():
    for change in ({"touching": ON_TABLE | {("hand", "table")}},
                   {"touching": ON_TABLE, "ssr": {("hand", "table"): "To"}}):
        esec = encode(lambda k: frame(k, **change) if k >= 30 else frame(k, ON_TABLE), 60)
        assert [c.frame for c in esec.columns] == [0, 30]
    moving = {"touching": ON_TABLE, "dsr": {("hand", "table"): "MA"}}
    frames = [frame(k, **moving) if k >= 30 else frame(k, ON_TABLE) for k in range(60)]
    assert [c.frame for c in encode_frames(frames).columns] == [0]
    every = RelationParams(dsr_columns="all")
    assert [c.frame for c in encode_frames(frames, every).columns] == [0, 30]


def test_a_dynamic_change_waits_for_the_next_column():
    def make(k):
        dsr = {("hand", "table"): "GC"} if k >= 30 else None  # the hand comes down ...
        ssr = {("hand", "table"): "To"} if k >= 60 else None  # ... and lands
        return frame(k, ON_TABLE, ssr=ssr, dsr=dsr)

    esec = encode(make, 120)
    assert [c.frame for c in esec.columns] == [0, 60]
    assert cell(esec.columns[1], "H,G") == ("N", "To", "GC")
    assert esec.columns[1].t == pytest.approx(2.0)


def test_a_flicker_shorter_than_flicker_time_makes_no_column():
    def make(k):
        t = set(ON_TABLE)
        if 30 <= k < 35:
            t.add(("hand", "table"))  # T/N flicker, 5 frames
        ssr = {("hand", "table"): "To"} if 60 <= k < 65 else None
        return frame(k, t, ssr=ssr)

    esec = encode(make, 150)
    assert [c.frame for c in esec.columns] == [0]
    # ... and a value still there flicker_time after its onset is a change
    esec = encode(lambda k: frame(k, ON_TABLE | ({("hand", "table")} if 30 <= k < 37
                                                  else set())), 150)
    assert [c.frame for c in esec.columns] == [0, 30, 37]


def test_a_short_value_that_gives_way_to_another_is_a_change():
    """A knife touches the cube for 3 frames and splits it (the cube is destroyed and
    gone, X): the touch did not revert, so it is a change of its own, before the split."""
    def make(k):
        t = ON_TABLE | {("hand", "lid")}
        if 60 <= k < 63:
            t.add(("lid", "cube"))
        gone = ("cube",) if k >= 63 else ()
        return frame(k, t, destroyed=gone, hidden=gone)

    esec = encode(make, 120)
    assert esec.roles["2"] == "cube"
    assert [c.tn[ROW["1,2"]] for c in esec.columns] == ["U", "T", "X"]
    assert [c.frame for c in esec.columns] == [0, 60, 63]


@pytest.mark.parametrize("outcome", ["X", "A"])
@pytest.mark.parametrize("touch_frames", [1, 2])
def test_a_split_within_the_merge_window_of_the_touch_is_one_event(touch_frames, outcome):
    """The same knife splitting the cube 1-2 frames after it touches it (within
    merge_window), or a cover hiding it: one event, the column reads X (A), as it does
    when it is seen in the frame of the touch; a touch's end (a hit's) makes a column."""
    def make(k):
        t = ON_TABLE | {("hand", "lid")}
        if 60 <= k < 60 + touch_frames:
            t.add(("lid", "cube"))
        gone = ("cube",) if k >= 60 + touch_frames else ()
        return frame(k, t, destroyed=gone if outcome == "X" else (), hidden=gone)

    esec = encode(make, 120)
    assert [c.tn[ROW["1,2"]] for c in esec.columns] == ["U", outcome]
    assert [c.frame for c in esec.columns] == [0, 60]


def test_changes_within_the_merge_window_share_a_column():
    def make(lag):
        def f(k):
            t = ON_TABLE | ({("hand", "table")} if k >= 30 else set())
            ssr = {("hand", "table"): "To"} if k >= 30 + lag else None
            return frame(k, t, ssr=ssr)
        return f

    esec = encode(make(2), 90)  # 2 frames apart: one column, at the first onset
    assert [c.frame for c in esec.columns] == [0, 30]
    assert cell(esec.columns[1], "H,G")[0] == "T"
    esec = encode(make(3), 90)  # 0.1 s apart: two
    assert [c.frame for c in esec.columns] == [0, 30, 33]


@pytest.mark.parametrize("pause", [0.1, 0.2, 0.4, 0.7, 1.0, 2.0])
def test_grasp_then_lift_gives_the_same_columns_whatever_the_pause(pause):
    """The hand touches the cube, then after ``pause`` lifts it off the table: two events,
    two columns, in that order, for quick and slow demonstrators alike."""
    lift = 30 + round(pause * FPS)

    def make(k):
        t = set(ON_TABLE)
        if k >= 30:
            t.add(("hand", "cube"))
        if k >= lift:
            t.discard(("cube", "table"))
        return frame(k, t)

    esec = encode(make, lift + 60)
    assert [c.frame for c in esec.columns] == [0, 30, lift]
    tn = [(c.tn[ROW["H,1"]], c.tn[ROW["1,G"]]) for c in esec.columns]
    assert tn == [("U", "U"), ("T", "T"), ("T", "N")]


@pytest.mark.parametrize("pause", [0.1, 0.2, 0.4, 0.7, 1.0, 2.0])
def test_release_then_leave_gives_the_same_columns_whatever_the_pause(pause):
    """The hand lets go of the cube on the box, then after ``pause`` moves more than the
    near distance away (SSR O): two columns."""
    leave = 120 + round(pause * FPS)

    def make(k):
        f = put_on_top(k)
        if k >= leave:
            return frame(k, _pairs(f), ssr={("hand", "cube"): "O"})
        return f

    esec = encode(make, leave + 60)
    assert [c.frame for c in esec.columns] == [0, 30, 60, 90, 120, leave]
    assert [c.ssr[ROW["H,1"]] for c in esec.columns][-2:] == ["Ab", "O"]
    assert [c.tn[ROW["H,1"]] for c in esec.columns][-2:] == ["N", "N"]


def test_a_short_touch_before_hiding_gives_T_then_A():
    """A cover held by the hand touches the block (role 2) 0.3 s before the block
    disappears under it: the chain shows the touch, then the block absent."""
    def make(k):
        t = ON_TABLE | {("hand", "lid")}
        if k >= 60:
            t.add(("lid", "cube"))
        return frame(k, t, hidden=("cube",) if k >= 69 else ())

    esec = encode(make, 120)
    assert esec.roles["2"] == "cube"
    assert [c.frame for c in esec.columns] == [0, 60, 69]
    assert [c.tn[ROW["1,2"]] for c in esec.columns] == ["U", "T", "A"]


def flick(touch_frames, moving=(), retouch=None, hand_moves=True, hand_hidden=(), fps=FPS):
    """The hand strikes the cube at frame 30 for ``touch_frames`` frames and leaves it
    (SSR hand-cube ArT while touching, else Ar); the cube moves in the frames
    ``moving``, the hand in every frame (``hand_moves``) and is out of sight in
    ``hand_hidden``; ``retouch``: the hand touches the cube again from that frame on."""
    def make(k):
        t = set(ON_TABLE)
        touching = 30 <= k < 30 + touch_frames or (retouch is not None and k >= retouch)
        if touching:
            t.add(("hand", "cube"))
        moved = ("hand",) * hand_moves + ("cube",) * (k in moving)
        return frame(k, t, hidden=("hand",) * (k in hand_hidden), fps=fps, moved=moved,
                     ssr={("hand", "cube"): "ArT" if touching else "Ar"})
    return make


@pytest.mark.parametrize("fps", [30.0, 25.0, 24.0])
@pytest.mark.parametrize("touch_frames", [1, 2, 3, 4])
def test_a_brief_touch_that_sets_the_object_moving_is_a_hit(touch_frames, fps):
    """A flick: the hand's touch lasts 1-4 frames (under flicker_time) and the cube,
    still until then, slides away: role 1 and two columns, the touch and its end, in
    T/N and in SSR, even when they are closer than the merge window."""
    end = 30 + touch_frames
    esec = encode_frames([flick(touch_frames, moving=range(end + 2, end + 22), fps=fps)(k)
                          for k in range(120)])
    assert esec.roles["1"] == "cube"
    assert [c.frame for c in esec.columns] == [0, 30, end]
    assert [c.tn[ROW["H,1"]] for c in esec.columns] == ["U", "T", "N"]
    assert [c.ssr[ROW["H,1"]] for c in esec.columns] == ["U", "ArT", "Ar"]


def test_a_hit_on_an_object_that_already_has_its_role():
    """The hand grasps the cube and lets go (not moving it), then flicks it: the flick's
    touch and its end are columns of H,1 too."""
    def make(k):
        t = set(ON_TABLE)
        touching = 10 <= k < 50 or 90 <= k < 93
        if touching:
            t.add(("hand", "cube"))
        return frame(k, t, moved=("hand", "cube") if 95 <= k < 115 else ("hand",),
                     ssr={("hand", "cube"): "ArT" if touching else "Ar"})

    esec = encode(make, 160)
    assert [c.frame for c in esec.columns] == [0, 10, 50, 90, 93]
    assert [c.tn[ROW["H,1"]] for c in esec.columns] == ["U", "T", "N", "T", "N"]
    assert [c.ssr[ROW["H,1"]] for c in esec.columns] == ["U", "ArT", "Ar", "ArT", "Ar"]


def test_a_hit_on_a_block_with_a_lid_on_it():
    """The struck cube slides away with the lid lying on it: both move, the cube is in
    touch with the moving lid, but nothing that moves holds it: a hit."""
    def make(k):
        t = set(ON_TABLE) | {("lid", "cube")}
        t.discard(("lid", "table"))
        if 30 <= k < 33:
            t.add(("hand", "cube"))
        return frame(k, t, moved=("hand", "cube", "lid") if 35 <= k < 55 else ("hand",))

    esec = encode(make, 120)
    assert esec.roles["1"] == "cube"
    assert [c.tn[ROW["H,1"]] for c in esec.columns][:3] == ["U", "T", "N"]
    assert [c.frame for c in esec.columns][:3] == [0, 30, 33]


@pytest.mark.parametrize("case", ["graze", "already moving", "touches again",
                                  "moves too late", "motion not known", "hand away"])
def test_a_brief_touch_that_moves_nothing_is_flicker(case):
    """A graze leaves the cube where it was; a cube already sliding when touched was not
    set moving by the touch; a touch just before the grasp flickers into it (the cube
    moves, the hand still, before the grasp is confirmed); a cube that starts to move
    more than flicker_time after the touch ended was moved by something else, also when
    the hand was out of sight in between; frames that do not say what moved (written by
    hand) see no hit."""
    make = {"graze": flick(3),
            "already moving": flick(3, moving=range(0, 60)),
            "touches again": flick(3, moving=range(36, 40), retouch=35, hand_moves=False),
            "moves too late": flick(3, moving=range(33 + 7, 60)),
            "motion not known": lambda k: frame(k, _pairs(flick(3)(k))),
            "hand away": flick(3, moving=range(70, 90), hand_hidden=range(34, 70))}[case]
    esec = encode(make, 120)
    if case == "touches again":
        assert [c.frame for c in esec.columns] == [0, 35]
        assert [c.tn[ROW["H,1"]] for c in esec.columns] == ["U", "T"]
    else:
        assert esec.roles["1"] is None
        assert [c.frame for c in esec.columns] == [0]


def test_a_hand_that_leaves_after_a_brief_touch_is_not_struck():
    """The hand puts the cube down, lets go, rests, brushes it for 2 frames and then
    leaves: the hand was still at the brush and then moves, but a hand is not struck."""
    def make(k):
        t = set(ON_TABLE)
        if 10 <= k < 50 or 60 <= k < 62:
            t.add(("hand", "cube"))
        return frame(k, t, moved=("hand",) if k < 45 or k >= 63 else ())

    esec = encode(make, 120)
    assert [c.frame for c in esec.columns] == [0, 10, 50]


def test_a_brief_touch_of_a_carried_object_is_not_a_hit():
    """The hand holds the cube still, the cube rests on the box for 3 frames, then the
    hand lifts it away: the cube starts moving after a brief touch, but the hand carries
    it; the box never moves. The touch is flicker: the box gets no role."""
    def make(k):
        t = set(ON_TABLE) | {("hand", "cube")}
        if 30 <= k < 33:
            t.add(("cube", "box"))
        return frame(k, t, moved=("hand", "cube") if k >= 35 else ())

    esec = encode(make, 120)
    assert esec.roles["1"] == "cube" and esec.roles["2"] is None
    assert [c.frame for c in esec.columns] == [0]


def test_a_dynamic_stop_is_dated_a_window_back():
    """The hand lands on the table at frame 30 and stops: the DSR sees it halt 10 frames
    later, and the column of the touch reads HT."""
    def make(k):
        t = ON_TABLE | ({("hand", "table")} if k >= 30 else set())
        if k < 30:
            dsr = {("hand", "table"): "GC"}
        else:
            dsr = {("hand", "table"): "FMT" if k < 40 else "HT"}
        return frame(k, t, dsr=dsr)

    esec = encode(make, 90)
    assert [c.frame for c in esec.columns] == [0, 30]
    assert cell(esec.columns[1], "H,G") == ("T", "Ab", "HT")


def test_a_dynamic_stop_is_never_dated_before_its_pairs_touch():
    """A lid coming down slowly reads HT a window after it rests on the table; the stop
    is not dated before the touch that made it an HT at all."""
    def make(k):
        t = ON_TABLE | {("hand", "cube")}
        if k >= 30:
            t.add(("hand", "table"))
        dsr = {("hand", "table"): "GC" if k < 33 else "HT"}
        ssr = {("hand", "cube"): "Ar"} if k >= 25 else None
        return frame(k, t, dsr=dsr, ssr=ssr)

    esec = encode(make, 90)
    assert [c.frame for c in esec.columns] == [0, 25, 30]
    assert cell(esec.columns[1], "H,G")[2] == "GC"
    assert cell(esec.columns[2], "H,G") == ("T", "Ab", "HT")


def test_a_stop_within_a_window_of_its_touch_is_dated_at_the_touch():
    """A hand arrives on the table still moving (FMT) and halts 3 frames later, seen 10
    frames after that and confirmed 6 later, while the touch's column is still open: the
    DSR cannot tell the halt from the touch, so the touch's column reads HT (the halt,
    dated a window back, would otherwise stand just outside the merge window). A halt 15
    frames after the touch comes after that column: the next column's."""
    def make(stop):
        def f(k):
            t = ON_TABLE | ({("hand", "table")} if k >= 30 else set())
            dsr = {("hand", "table"): "GC" if k < 30 else "FMT" if k < stop + 10 else "HT"}
            ssr = {("hand", "table"): "ArT"} if k >= 80 else None   # a later column
            return frame(k, t, dsr=dsr, ssr=ssr)
        return f

    esec = encode(make(33), 120)
    assert [c.frame for c in esec.columns] == [0, 30, 80]
    assert cell(esec.columns[1], "H,G") == ("T", "Ab", "HT")
    esec = encode(make(45), 120)
    assert [c.frame for c in esec.columns] == [0, 30, 80]
    assert cell(esec.columns[1], "H,G") == ("T", "Ab", "FMT")
    assert cell(esec.columns[2], "H,G") == ("T", "ArT", "HT")


def sawing(pair_dsr):
    """The hand grips the cube (frame 10), lays it on the box (frame 30) and at frame 60
    the pair ``pair_dsr`` starts moving across its partner (FMT) with no touching or
    static change; the cube comes to rest again at frame 90 (seen 10 frames later)."""
    def make(k):
        t = ON_TABLE | ({("hand", "cube")} if k >= 10 else set())
        if k >= 30:
            t |= {("cube", "box")}
        dsr = {pair: ("FMT" if 60 <= k < 100 else "HT") for pair in pair_dsr if k >= 30}
        return frame(k, t, dsr=dsr)
    return make


def test_an_object_that_starts_to_move_across_another_makes_a_column():
    esec = encode(sawing([("cube", "box")]), 150)   # a knife that saws on the bread
    assert [c.frame for c in esec.columns] == [0, 10, 30, 60, 90]
    assert [cell(c, "1,2")[2] for c in esec.columns[2:]] == ["HT", "FMT", "HT"]
    # the paper's Figure 1 rule: only touching and static changes make columns
    none = RelationParams(dsr_columns="none")
    frames = [sawing([("cube", "box")])(k) for k in range(150)]
    assert [c.frame for c in encode_frames(frames, none).columns] == [0, 10, 30]


@pytest.mark.parametrize("pair", [("hand", "cube"), ("cube", "table"), ("box", "table")])
def test_moving_across_the_hand_or_the_ground_makes_no_column(pair):
    """A hand sliding on what it holds or an object sliding on the table is motion of
    the hand or of the whole, not an event between two objects."""
    esec = encode(sawing([pair]), 150)
    assert [c.frame for c in esec.columns] == [0, 10, 30]


def test_a_role_is_back_dated_to_its_touch_onset():
    def make(k):
        return frame(k, ON_TABLE | ({("hand", "cube")} if k >= 30 else set()))

    state = run(make(k) for k in range(36))  # confirmed at frame 36 = 1.2 s
    assert state.roles[1] is None
    state = esec_core.step(state, make(36), PARAMS)
    assert esec_core.to_esec(state).roles["1"] == "cube"
    esec = esec_core.to_esec(run(make(k) for k in range(30 + DELAY + 1)))
    c = esec.columns[1]  # known at 1.2 s, but stamped with the onset
    assert (c.t, c.frame) == (pytest.approx(1.0), 30)
    assert cell(c, "H,1") == ("T", "Ab", "S") and cell(c, "1,G") == ("T", "Ab", "S")


def test_confirming_a_role_keeps_the_events_that_follow_it():
    """The cube is lifted 4 frames after the grasp, before the grasp's role is confirmed:
    the grasp and the lift stay two columns."""
    def make(k):
        t = set(ON_TABLE)
        if k >= 30:
            t.add(("hand", "cube"))
        if k >= 34:
            t.discard(("cube", "table"))
        return frame(k, t)

    esec = encode(make, 90)
    assert esec.roles["1"] == "cube"
    assert [c.frame for c in esec.columns] == [0, 30, 34]
    assert [c.tn[ROW["1,G"]] for c in esec.columns] == ["U", "T", "N"]


@pytest.mark.parametrize("fps", [25.0, 24.0, 29.97])
def test_a_role_is_back_dated_at_frame_rates_not_dividing_flicker_time(fps):
    """At 24 fps the touch is confirmed 5 frames (0.208 s) after its onset."""
    onset = int(fps)

    def make(k):
        return frame(k, ON_TABLE | ({("hand", "cube")} if k >= onset else set()), fps=fps)

    esec = encode_frames([make(k) for k in range(3 * onset)], PARAMS)
    assert esec.roles["1"] == "cube"
    assert [c.frame for c in esec.columns] == [0, onset]
    assert esec.columns[1].t == pytest.approx(onset / fps)


def test_the_live_chain_is_a_prefix_of_the_final_one():
    state = esec_core.initial_state(NAMES, KINDS)
    seen = []
    for k in range(160):
        state = esec_core.step(state, put_on_top(k), PARAMS)
        seen.append(esec_core.to_esec(state).columns)
    final = esec_core.to_esec(state, flush=True).columns
    for columns in seen:
        assert final[:len(columns)] == columns


def test_put_on_top_chain():
    esec = encode(put_on_top, 160)
    assert [c.frame for c in esec.columns] == [0, 30, 60, 90, 120]
    tn = {p: [c.tn[ROW[p]] for c in esec.columns] for p in ("H,1", "H,2", "1,2", "1,G", "2,G")}
    assert tn == {"H,1": ["U", "T", "T", "T", "N"],
                  "H,2": ["U", "U", "U", "N", "N"],
                  "1,2": ["U", "U", "U", "T", "T"],
                  "1,G": ["U", "T", "N", "N", "N"],
                  "2,G": ["U", "U", "U", "T", "T"]}
    assert esec.tot == pytest.approx(159 / 30)


# ---------------------------------------------------------------------------- Esec


def test_sec_keeps_only_the_columns_where_tn_changes():
    def make(k):
        t = set(ON_TABLE)
        if k >= 30:
            t.add(("hand", "cube"))
        dsr = {("hand", "cube"): "MT"} if k >= 60 else None  # DSR only: not a SEC column
        ssr = {("cube", "table"): "To"} if k >= 90 else None  # SSR only
        if k >= 120:
            t.discard(("cube", "table"))
        return frame(k, t, ssr=ssr, dsr=dsr)

    esec = encode(make, 150)
    assert [c.frame for c in esec.columns] == [0, 30, 90, 120]  # DSR alone: no column
    assert cell(esec.columns[2], "H,1")[2] == "MT"
    sec = esec.sec()
    assert [c.frame for c in sec.columns] == [0, 30, 120]
    assert sec.columns == (esec.columns[0], esec.columns[1], esec.columns[3])
    assert sec.roles == esec.roles and sec.tot == esec.tot


def test_json_round_trip():
    esec = encode(put_on_top, 160)
    data = json.loads(json.dumps(esec.to_json()))
    assert data["format"] == "esec/1"
    assert data["pairs"] == list(PAIRS)
    assert data["roles"] == {"H": "hand", "1": "cube", "2": "box", "3": None, "G": "table"}
    assert data["tot"] == pytest.approx(159 / 30)
    assert len(data["columns"]) == 5
    for c in data["columns"]:
        assert len(c["tn"]) == len(c["ssr"]) == len(c["dsr"]) == 10
    back = Esec.from_json(data)
    assert back.to_json() == esec.to_json()
    assert back.roles == esec.roles and back.pairs == esec.pairs
    for a, b in zip(back.columns, esec.columns, strict=True):
        assert (a.frame, a.tn, a.ssr, a.dsr) == (b.frame, b.tn, b.ssr, b.dsr)
        assert a.t == pytest.approx(b.t, abs=1e-6)
    with pytest.raises(ValueError):
        Esec.from_json({**data, "format": "esec/0"})
