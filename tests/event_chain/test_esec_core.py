"""Roles, cells and columns of the event chain built by esec_drake.event_chain.esec_core.

The relation frames are written by hand (no geometry): ``frame(k, touching=...)`` is
frame k at 30 fps with the given pairs touching, every SSR "Ab" and every DSR "S" unless
overridden. min_duration is 0.5 s = 15 frames.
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
assert PARAMS.min_duration == 0.5
NAMES = ("hand", "table", "cube", "box", "lid", "ball")
KINDS = ("hand", "ground", "object", "object", "object", "object")
ROW = {p: i for i, p in enumerate(PAIRS)}  # "H,1" -> 0, ... "3,G" -> 9


def frame(k, touching=(), hidden=(), destroyed=(), ssr=None, dsr=None, fps=FPS,
          names=NAMES, kinds=KINDS) -> RelationFrame:
    """Frame k (t = k / fps). ``touching``: pairs of names; ``ssr``: {(a, b): value} sets
    ssr[a, b] only; ``dsr``: {(a, b): value} sets both orders."""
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
    return RelationFrame(k / fps, k, tuple(names), tuple(kinds), visible, gone, touch, s, d)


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
    return esec_core.to_esec(state, final=True)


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


def test_a_hand_touch_shorter_than_min_duration_assigns_nothing():
    def make(k):
        t = set(ON_TABLE)
        if 20 <= k < 30:  # 10 frames, 1/3 s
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
    c = at(esec, 60)  # back-dated to the lift, not the confirmation at frame 75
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
    assert esec.tot is None
    assert esec_core.to_esec(state, final=True).tot == pytest.approx(149 / 30)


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


def test_first_column_when_the_hand_first_appears_after_min_duration():
    def make(k):
        return frame(k, ON_TABLE, hidden=("hand",) if k < 20 else ())

    state = run(make(k) for k in range(35))
    assert state.columns == ()  # the hand seen from 20/30 s to 34/30 s: not 0.5 s yet
    state = esec_core.step(state, make(35), PARAMS)
    assert len(state.columns) == 1
    c = state.columns[0]
    assert (c.t, c.frame) == (pytest.approx(20 / 30), 20)
    assert len(c.tn) == len(c.ssr) == len(c.dsr) == 10


def test_frames_without_the_hand_are_skipped():
    state = run(put_on_top(k) for k in range(40))
    f = frame(40, {("hand", "cube"), ("cube", "box")}, hidden=("hand",))
    assert esec_core.step(state, f, PARAMS) is state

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


def test_tot_is_the_hands_last_minus_first_visible_time():
    def make(k):
        return frame(k, ON_TABLE, hidden=("hand",) if k < 10 or k > 100 else ())

    assert encode(make, 130).tot == pytest.approx((100 - 10) / 30)


def test_a_persisting_change_makes_a_column_min_duration_later():
    def make(k):
        return frame(k, ON_TABLE, dsr={("hand", "table"): "GC"} if k >= 30 else None)

    state = run(make(k) for k in range(45))
    assert len(state.columns) == 1  # the change is 14 frames old
    state = esec_core.step(state, make(45), PARAMS)
    assert len(state.columns) == 2
    c = state.columns[1]
    assert (c.t, c.frame) == (pytest.approx(1.0), 30)
    assert cell(c, "H,G") == ("N", "Ab", "GC")


def test_any_cell_change_makes_a_column():
    for change in ({"touching": ON_TABLE | {("hand", "table")}},
                   {"touching": ON_TABLE, "ssr": {("hand", "table"): "To"}},
                   {"touching": ON_TABLE, "dsr": {("hand", "table"): "MA"}}):
        esec = encode(lambda k: frame(k, **change) if k >= 30 else frame(k, ON_TABLE), 60)
        assert [c.frame for c in esec.columns] == [0, 30]


def test_a_flicker_shorter_than_min_duration_makes_no_column():
    def make(k):
        t = set(ON_TABLE)
        if 30 <= k < 40:
            t.add(("hand", "table"))  # T/N flicker, 1/3 s
        ssr = {("hand", "table"): "To"} if 60 <= k < 74 else None  # 14 frames
        dsr = {("hand", "table"): "GC"} if 90 <= k < 92 else None
        return frame(k, t, ssr=ssr, dsr=dsr)

    esec = encode(make, 150)
    assert [c.frame for c in esec.columns] == [0]


def test_changes_closer_than_min_duration_merge_into_one_column():
    def make(k):
        ssr = {("hand", "table"): "To"} if k >= 39 else None  # 0.3 s after the dsr
        dsr = {("hand", "table"): "GC"} if k >= 30 else None
        return frame(k, ON_TABLE, ssr=ssr, dsr=dsr)

    state = run(make(k) for k in range(53))
    assert len(state.columns) == 1  # the later change is not yet 0.5 s old
    esec = encode(make, 90)
    assert [c.frame for c in esec.columns] == [0, 30]
    assert cell(esec.columns[1], "H,G") == ("N", "To", "GC")
    assert esec.columns[1].t == pytest.approx(1.0)


def test_changes_further_apart_make_two_columns():
    def make(k):
        ssr = {("hand", "table"): "To"} if k >= 46 else None
        dsr = {("hand", "table"): "GC"} if k >= 30 else None
        return frame(k, ON_TABLE, ssr=ssr, dsr=dsr)

    esec = encode(make, 90)
    assert [c.frame for c in esec.columns] == [0, 30, 46]
    assert cell(esec.columns[1], "H,G") == ("N", "Ab", "GC")
    assert cell(esec.columns[2], "H,G") == ("N", "To", "GC")


def test_a_column_is_stamped_with_the_earliest_onset_of_the_cells_it_changes():
    def make(k):
        # ssr flickers at 25..28 and is back before the dsr changes for good at 30;
        # the T/N changes at 36. The dsr goes S -> GC (30) -> MA (33): it took the value
        # it keeps at 33.
        ssr = {("hand", "table"): "To"} if 25 <= k < 29 else None
        dsr = {("hand", "table"): "GC" if k < 33 else "MA"} if k >= 30 else None
        t = ON_TABLE | ({("hand", "table")} if k >= 36 else set())
        return frame(k, t, ssr=ssr, dsr=dsr)

    esec = encode(make, 90)
    assert [c.frame for c in esec.columns] == [0, 33]
    assert esec.columns[1].t == pytest.approx(33 / 30)
    assert cell(esec.columns[1], "H,G") == ("T", "Ab", "MA")


def test_a_role_is_back_dated_to_its_touch_onset():
    def make(k):
        return frame(k, ON_TABLE | ({("hand", "cube")} if k >= 30 else set()))

    state = run(make(k) for k in range(45))  # confirmed at frame 45 = 1.5 s
    assert len(state.columns) == 1 and state.roles[1] is None
    state = esec_core.step(state, make(45), PARAMS)
    assert esec_core.to_esec(state).roles["1"] == "cube"
    assert len(state.columns) == 2  # known at 1.5 s, but stamped with the onset
    c = state.columns[1]
    assert (c.t, c.frame) == (pytest.approx(1.0), 30)
    assert cell(c, "H,1") == ("T", "Ab", "S") and cell(c, "1,G") == ("T", "Ab", "S")


@pytest.mark.parametrize("fps", [25.0, 24.0, 29.97])
def test_a_role_is_back_dated_at_frame_rates_not_dividing_min_duration(fps):
    """At 25 fps the touch is confirmed 13 frames (0.52 s) after its onset."""
    onset = int(fps)

    def make(k):
        return frame(k, ON_TABLE | ({("hand", "cube")} if k >= onset else set()), fps=fps)

    esec = encode_frames([make(k) for k in range(3 * onset)], PARAMS)
    assert esec.roles["1"] == "cube"
    assert [c.frame for c in esec.columns] == [0, onset]
    assert esec.columns[1].t == pytest.approx(onset / fps)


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
    assert [c.frame for c in esec.columns] == [0, 30, 60, 90, 120]
    sec = esec.sec()
    assert [c.frame for c in sec.columns] == [0, 30, 120]
    assert sec.columns == (esec.columns[0], esec.columns[1], esec.columns[4])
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
