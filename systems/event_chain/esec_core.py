"""Building an ESEC from relation frames, causally, one frame at a time (no Drake here).

Roles (docs/design.md section "Roles"), decided on touch events that persisted
``flicker_time``:

* H is the hand, G the ground (given by the objects' kinds).
* 1 is the first object the hand touches.
* 2 is the first further object whose touching relation with 1 changes after that
  (it starts or stops touching 1: put_on_top, take_down, hide, push, cut, ...).
* 3 is the next further object that comes into contact with 1 or 2 after 2 exists.

A role's rows read U before the role exists. A pair with a destroyed object reads X, a
pair with an object that was seen but is not visible now reads A (all three sub-rows).
The chain exists while the hand is seen: frames without the hand change no cell (their
time still passes, so changes seen before are put into columns).

Columns (docs/design.md section "Event chain columns"): the paper makes a new column
whenever a relation changes. The 30 cells are computed every frame and each is
debounced on its own: a new value that reverts within ``flicker_time`` is flicker and is
dropped; one that persists, or that gives way to a third value rather than reverting,
is a change, dated at its onset (the first frame with the new value). Changes whose
onsets lie within ``merge_window`` of the earliest one share a column, stamped with that
earliest onset; a later change makes the next column, and so does the end of a touch
begun in the group (a hit's touch and its end are two events however close; a touch and
the split or the hiding it makes a frame later are one). Nothing waits for the whole
table to be quiet, so a grasp and the lift 0.1 s after it are two columns, and a motion
during which some DSR cell keeps changing hides no event.

A hit is the exception to flicker: a touch shorter than ``flicker_time`` after which an
object of the pair (kind object), still when the touch began, is seen moving (the two
apart, and it not carried, ``_set_moving``) by ``flicker_time`` after the touch ended,
is a touch and its end (a flick, a knock: the impulse lasts 50-100 ms). Its touch gives
roles as a longer one does, and the T/N and SSR values its pair took while it lasted are
changes; the cells since its onset are recomputed once it is known, as for a role. A
graze moves nothing, and camera noise does not shift a box by the stable distance
(``RelationFrame.moved``).

A T/N or SSR change makes a column; a DSR change does so only as
``RelationParams.dsr_columns`` says (by default when one of two objects starts or stops
moving across the other, FMT: a knife that starts to saw on the bread); otherwise it is
recorded in the next column.

The DSR looks back one ``dsr_window``: a motion that stops is seen to have stopped a
window late. A DSR cell that goes from a moving value (MT, FMT, GC, MA) to a still one
(HT, S) is therefore dated ``dsr_window`` before it was seen, but never before that
cell's previous change: the stop belongs with the event that ended the motion (a touch,
a release), not a column of its own; one that falls within a window after its pair's
touch while the touch's column is still open is dated at the touch. A motion that
starts is seen as soon as it has covered the stable distance, which is when the
touching changes it causes are seen too, so those changes are dated as seen. A column is made once no change can be dated into
it any more: ``merge_window + flicker_time + dsr_window`` after its first onset.

A new role is confirmed ``flicker_time`` after its touch began; the cells since then are
recomputed with it, from the state the chain had at that touch, so the columns after the
touch keep their own onsets.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from esec_drake.event_chain.port_types import PAIRS, ROLES, Esec, EsecColumn, RelationFrame
from esec_drake.event_chain.relation_params import RelationParams
from esec_drake.perception.observations import GROUND, HAND, OBJECT
from esec_drake.port_values import SharedWhenCopied

_ROLE_INDEX = {r: i for i, r in enumerate(ROLES)}
_PAIR_ROLES = tuple((_ROLE_INDEX[p.split(",")[0]], _ROLE_INDEX[p.split(",")[1]]) for p in PAIRS)
_EPS = 1e-9
_N = len(PAIRS)
_CELLS = 3 * _N
_DSR = range(2 * _N, 3 * _N)  # the DSR cells' indices in the 30-cell state
# A DSR cell that leaves a moving value for a still one saw the motion stop a window ago.
_MOVING = frozenset(("MT", "FMT", "GC", "MA"))
_STILL = frozenset(("HT", "S"))
# The DSR values of two objects that touch
_TOUCHING = frozenset(("MT", "HT", "FMT"))
# The pairs of two objects (roles 1, 2, 3: neither the hand nor the ground)
_OBJECT_PAIRS = frozenset(k for k, p in enumerate(PAIRS) if "H" not in p and "G" not in p)


@dataclass(frozen=True)
class CellTracks(SharedWhenCopied):
    """The per-cell debouncing and the changes not yet in a column (immutable).

    ``value`` is each cell's confirmed value (None before the first frame), ``candidate``
    a differing raw value not yet confirmed and ``candidate_since`` its onset (t, frame);
    ``last_change`` is the (t, frame) onset of each cell's last confirmed change.
    ``pending`` holds confirmed changes (t, frame, cell, value) not yet in a column,
    sorted by onset; ``last_cells`` are the cells with every change of a closed group
    (the last column's, and DSR changes waiting for the next column) and ``closed`` the
    latest onset a closed group has taken (later changes go to later columns). ``frames`` are
    the (t, frame) of the recent frames, to date a DSR stop a window back.
    """

    value: tuple = (None,) * _CELLS
    candidate: tuple = (None,) * _CELLS
    candidate_since: tuple = (None,) * _CELLS
    last_change: tuple = (None,) * _CELLS
    pending: tuple = ()
    columns: tuple[EsecColumn, ...] = ()
    last_cells: tuple | None = None
    closed: float = -np.inf
    frames: tuple = ()


@dataclass(frozen=True)
class ChainState(SharedWhenCopied):
    """Everything the accumulator remembers (immutable: each frame makes a new one).

    ``touch`` is the debounced touching matrix used for roles; ``touch_raw`` /
    ``touch_since`` / ``touch_since_frame`` time a raw change until it is confirmed.
    ``roles`` holds the object index of H, 1, 2, 3, G (None while unassigned).
    ``cells`` is the columns' debouncing (``CellTracks``). ``recent`` keeps, for the frames
    since the oldest touch change not yet confirmed, each relation frame with the
    ``CellTracks`` from before it: a role is confirmed ``flicker_time`` after its touch,
    and the cells since then are recomputed with it; it reaches back to the onsets of
    the ``brief`` touches too. ``touch_still[a, b]``: object a was still at the onset of
    the raw touch change of (a, b) now timed. ``brief`` holds the touches shorter than
    ``flicker_time`` that may yet prove to be hits, as (onset t, onset frame, end t, end
    frame, a, b, a still, b still), for ``flicker_time`` after their end; ``hits`` the
    hits confirmed (onset t, end t, a, b), kept while a replay may reach them or their
    end is still a candidate (``flicker_time`` after it).
    """

    names: tuple[str, ...]
    kinds: tuple[str, ...]
    roles: tuple[int | None, ...]
    seen: np.ndarray
    touch: np.ndarray
    touch_raw: np.ndarray
    touch_since: np.ndarray
    touch_since_frame: np.ndarray
    cells: CellTracks = CellTracks()
    hand_first: float | None = None
    hand_last: float | None = None
    recent: tuple = ()
    touch_still: np.ndarray | None = None
    brief: tuple = ()
    hits: tuple = ()

    @property
    def columns(self) -> tuple[EsecColumn, ...]:
        return self.cells.columns


def initial_state(names, kinds) -> ChainState:
    """The state before the first frame; checks there is exactly one hand and one ground."""
    kinds = tuple(kinds)
    for kind in (HAND, GROUND):
        if kinds.count(kind) != 1:
            raise ValueError(f"need exactly one object of kind {kind!r}, got {kinds.count(kind)}")
    n = len(names)
    roles = [None] * len(ROLES)
    roles[_ROLE_INDEX["H"]] = kinds.index(HAND)
    roles[_ROLE_INDEX["G"]] = kinds.index(GROUND)
    z = np.zeros((n, n), dtype=bool)
    return ChainState(tuple(names), kinds, tuple(roles), np.zeros(n, dtype=bool), z, z.copy(),
                      np.full((n, n), np.nan), np.zeros((n, n), dtype=int))


def _set_moving(kinds, frame: RelationFrame, raw: np.ndarray) -> np.ndarray:
    """(n,) the objects (kind "object", not destroyed) that move now and are not carried:
    held by a moving hand, or touching a moving object so held (a knife the hand lifts
    off the piece it rested on, a grain in a spoon). A block struck with a lid on it
    moves with the lid and is still set moving."""
    is_hand = np.array([k == "hand" for k in kinds])
    moving = frame.moved
    held = (raw & (moving & is_hand)[None, :]).any(axis=1)
    carried = held | (raw & (moving & held)[None, :]).any(axis=1)
    is_object = np.array([k == "object" for k in kinds])
    return moving & is_object & ~frame.destroyed & ~carried


def _debounce_touch(state: ChainState, frame: RelationFrame, flicker_time: float):
    """Confirm raw touch changes that persisted ``flicker_time``, and hits.

    A touch that ends sooner is flicker unless it is a hit: an object of the pair that
    was still when the touch began is seen moving, the two apart again and it not
    carried (``_set_moving``), by ``flicker_time`` after the touch ended (a flick, a
    knock). A hand that grazes a block leaves it where it was, and camera noise does not
    shift a box by the stable distance; a pair that touches again before that was
    flickering into its touch.

    Returns the new (touch, touch_raw, touch_since, touch_since_frame, touch_still,
    brief), the confirmed events as (onset t, onset frame, i, j, now touching), oldest
    first (a hit gives two, its touch and its end), and the hits confirmed now. Pairs
    with an object out of sight keep their last raw value.
    """
    n = len(state.names)
    vis = frame.visible[:, None] & frame.visible[None, :]
    raw = np.where(vis, frame.touching, state.touch_raw)
    changed = raw != state.touch_raw
    since = np.where(changed, frame.t, state.touch_since)
    since_frame = np.where(changed, frame.frame, state.touch_since_frame)
    was_still = state.touch_still if state.touch_still is not None else np.zeros((n, n), bool)
    moved = frame.moved
    still = was_still if moved is None else np.where(changed, ~moved[:, None], was_still)
    differs = raw != state.touch
    confirm = differs & (frame.t - since >= flicker_time - _EPS)
    events = [(float(since[a, b]), int(since_frame[a, b]), int(a), int(b), bool(raw[a, b]))
              for a, b in zip(*np.nonzero(np.triu(confirm, 1)))]
    touch = np.where(confirm, raw, state.touch)
    # a brief touch is a hit only if the motion is seen within flicker_time of its end
    # (aged first: the first frame after the hand was out of sight may be much later)
    brief = [e for e in state.brief
             if not raw[e[4], e[5]] and frame.t - e[2] <= flicker_time + _EPS]
    hits = []
    if moved is not None:
        # a touch that ended before it was confirmed, and lasted less than flicker_time
        # (not a long one whose frames were skipped while the hand was out of sight)
        ended = (changed & ~raw & ~state.touch
                 & (frame.t - state.touch_since <= flicker_time + _EPS))
        brief += [(float(state.touch_since[a, b]), int(state.touch_since_frame[a, b]),
                   frame.t, frame.frame, int(a), int(b), bool(was_still[a, b]),
                   bool(was_still[b, a])) for a, b in zip(*np.nonzero(np.triu(ended, 1)))]
        struck = _set_moving(state.kinds, frame, raw) if brief else None
        for t0, f0, t1, f1, a, b, still_a, still_b in brief:
            if (still_a and struck[a]) or (still_b and struck[b]):
                hits.append((t0, t1, a, b))
                events += [(t0, f0, a, b, True), (t1, f1, a, b, False)]
        hit_pairs = {(h[2], h[3]) for h in hits}
        brief = [e for e in brief if (e[4], e[5]) not in hit_pairs]
    brief = [e for e in brief if frame.t - e[2] < flicker_time - _EPS]
    since = np.where(differs & ~confirm, since, np.nan)
    return touch, raw, since, since_frame, still, tuple(brief), sorted(events), hits


def _assign_roles(state: ChainState, events, roles: list, onsets: list):
    """Give roles 1, 2, 3 from confirmed touch events (in onset order)."""
    kinds = state.kinds
    h = roles[_ROLE_INDEX["H"]]
    for t0, f0, a, b, on in events:
        for x, y in ((a, b), (b, a)):
            if kinds[y] != OBJECT or y in roles:
                continue
            r1, r2 = roles[1], roles[2]
            if r1 is None and x == h and on:
                roles[1] = y
            elif r1 is not None and r2 is None and x == r1:
                roles[2] = y
            elif r2 is not None and roles[3] is None and x in (r1, r2) and on:
                roles[3] = y
            else:
                continue
            onsets.append((t0, f0))
            break


def column_cells(frame: RelationFrame, roles, seen) -> tuple:
    """The 30 cells, T/N rows of the ten pairs then SSR then DSR, for the current roles."""
    tn, ssr, dsr = [], [], []
    for ra, rb in _PAIR_ROLES:
        a, b = roles[ra], roles[rb]
        if a is None or b is None:
            cell = ("U", "U", "U")
        elif frame.destroyed[a] or frame.destroyed[b]:
            cell = ("X", "X", "X")
        elif not (frame.visible[a] and frame.visible[b]):
            cell = ("A", "A", "A") if seen[a] and seen[b] else ("U", "U", "U")
        else:
            cell = ("T" if frame.touching[a, b] else "N", frame.ssr[a, b], frame.dsr[a, b])
        tn.append(cell[0])
        ssr.append(cell[1])
        dsr.append(cell[2])
    return tuple(tn + ssr + dsr)


def _frame_at_or_after(frames: tuple, t: float) -> tuple:
    """The first recent (t, frame) at or after ``t`` (the newest one if none is)."""
    for entry in frames:
        if entry[0] >= t - _EPS:
            return entry
    return frames[-1]


def _confirmed_onset(tracks: CellTracks, i: int, old, new, onset: tuple, last_change: list,
                     since: list, params: RelationParams) -> tuple:
    """The (t, frame) a confirmed change of cell ``i`` from ``old`` to ``new``, first seen
    at ``onset``, is dated at. A DSR stop is dated a window back (see the module
    docstring), but not before the cell's own last change, nor before the last change
    (or pending change) of the same pair's touching, which decides whether the pair reads
    HT or S at all, nor into a column already made."""
    if i not in _DSR or old not in _MOVING or new not in _STILL:
        return onset
    touching = i - 2 * _N  # the T/N cell of the same pair (processed before the DSR cells)
    floor = [tracks.closed + _EPS, onset[0] - params.dsr_window]
    floor += [x[0] for x in (last_change[i], last_change[touching], since[touching])
              if x is not None]
    at = max(floor)
    # A stop within one window of the pair's touch, while the touch's column is open, is
    # that touch's: the DSR cannot tell them apart (a hand that arrives on a block still
    # moving, a block set down).
    touch = [x[0] for x in (last_change[touching], since[touching]) if x is not None]
    if touch and max(touch) > tracks.closed and at - max(touch) < params.dsr_window:
        at = max(touch)
    return _frame_at_or_after(tracks.frames, at)


def _hit_cells(hits: tuple, roles) -> tuple:
    """(cell, onset t, end t) of the T/N and SSR cells of each hit's pair, for ``roles``."""
    out = []
    for t0, t1, a, b in hits:
        for k, (ra, rb) in enumerate(_PAIR_ROLES):
            if {roles[ra], roles[rb]} == {a, b}:
                out += [(k, t0, t1), (_N + k, t0, t1)]
    return tuple(out)


def _debounce_cells(tracks: CellTracks, cells: tuple, frame: RelationFrame,
                    params: RelationParams, hit_cells: tuple = ()) -> CellTracks:
    """One frame of per-cell debouncing: new confirmed changes go to ``pending``.
    ``hit_cells`` (``_hit_cells``): a value that a hit's pair took while the hit lasted is
    a change, however brief."""
    now = (frame.t, frame.frame)
    if tracks.value[0] is None:  # the first frame: every cell starts here
        pending = tuple((frame.t, frame.frame, i, c) for i, c in enumerate(cells))
        return replace(tracks, value=cells, last_change=(now,) * _CELLS, pending=pending)
    if cells == tracks.value and not any(c is not None for c in tracks.candidate):
        return tracks
    value, candidate = list(tracks.value), list(tracks.candidate)
    since, last_change = list(tracks.candidate_since), list(tracks.last_change)
    # the T/N cells come first, so a DSR cell below sees its pair's touching of this frame
    confirmed = []

    def confirm(i, new_value, onset):
        onset = _confirmed_onset(tracks, i, value[i], new_value, onset, last_change, since,
                                 params)
        confirmed.append((onset[0], onset[1], i, new_value))
        value[i], last_change[i] = new_value, onset
        candidate[i] = since[i] = None

    for i, c in enumerate(cells):
        if c == value[i] and (candidate[i] is None or not any(
                k == i and t0 - _EPS <= since[i][0] < t1 for k, t0, t1 in hit_cells)):
            candidate[i] = since[i] = None  # back to the confirmed value: flicker
            continue
        if candidate[i] is not None and c != candidate[i]:
            # the new value went on to a third one instead of reverting (a knife that
            # touches the bread and splits it at once: T, then X), or it was a hit's and
            # reverts at the hit's end: it was a change
            confirm(i, candidate[i], since[i])
        if c != candidate[i]:
            candidate[i], since[i] = c, now
        # A cell leaving U comes into being (its role was just given, its object first
        # seen): not a flicker to wait out.
        if value[i] == "U" or frame.t - since[i][0] >= params.flicker_time - _EPS:
            confirm(i, c, since[i])
    pending = tracks.pending
    if confirmed:
        pending = tuple(sorted(pending + tuple(confirmed), key=lambda e: (e[0], e[2])))
    return replace(tracks, value=tuple(value), candidate=tuple(candidate),
                   candidate_since=tuple(since), last_change=tuple(last_change),
                   pending=pending)


def _makes_column(i: int, old, new, params: RelationParams) -> bool:
    """Whether a change of cell ``i`` from ``old`` to ``new`` makes a column
    (``RelationParams.dsr_columns``)."""
    if i < 2 * _N or params.dsr_columns == "all":
        return True
    if params.dsr_columns == "objects":   # one object starts or stops moving across another
        return ("FMT" in (old, new) and old in _TOUCHING and new in _TOUCHING
                and (i - 2 * _N) in _OBJECT_PAIRS)
    return False


def _column_making(pending: tuple, cells, params: RelationParams) -> list[bool]:
    """``_makes_column`` of each pending change, after the cells of the last group."""
    prior = list(cells) if cells is not None else [None] * _CELLS
    out = []
    for _, _, i, value in pending:
        out.append(_makes_column(i, prior[i], value, params))
        prior[i] = value
    return out


def _close_columns(tracks: CellTracks, t: float, params: RelationParams,
                   flush: bool = False) -> CellTracks:
    """Close the groups of changes no later change can be dated into any more (all of
    them: ``flush``). A group is the changes within ``merge_window`` of its first
    column-making change (a T/N or SSR change, and the DSR changes ``dsr_columns`` names),
    with the DSR changes dated before it, and ends before a touch begun in it ends; it
    makes a column if it changes a column-making cell, otherwise its DSR changes wait
    for the next column."""
    delay = params.merge_window + params.flicker_time + params.dsr_window
    pending, columns, cells = tracks.pending, tracks.columns, tracks.last_cells
    closed = tracks.closed
    while True:
        makes = _column_making(pending, cells, params)
        first = next((e[0] for e, m in zip(pending, makes) if m), None)
        if first is None or not (flush or t - first >= delay - _EPS):
            break
        # A touch and its end are two columns, however close (a hit's): the group ends
        # before the onset of the end. A touch and what it does at once, a knife's split
        # or a cover's hiding a frame later, is one event.
        end = first + params.merge_window + _EPS
        touched = set()
        for e in pending:
            if e[0] > end:
                break
            if e[2] < _N and e[3] == "N" and e[2] in touched:
                end = e[0] - _EPS
                break
            if e[2] < _N and e[3] == "T":
                touched.add(e[2])
        group = [e for e in pending if e[0] <= end]
        pending = pending[len(group):]
        cells = list(cells) if cells is not None else [None] * _CELLS
        for _, _, i, value in group:
            cells[i] = value
        cells = tuple(cells)
        closed = max(closed, group[-1][0])
        made = [e for e, m in zip(group, makes) if m
                and (not columns or cells[e[2]] != columns[-1].cells[e[2]])]
        if not made:
            continue  # a change and its undoing, both within the window
        t0, f0 = min((e[0], e[1]) for e in made)
        columns = columns + (EsecColumn(t0, int(f0), cells[:_N], cells[_N:2 * _N],
                                        cells[2 * _N:]),)
    if pending is tracks.pending:
        return tracks
    return replace(tracks, pending=pending, columns=columns, last_cells=cells, closed=closed)


def _advance_cells(tracks: CellTracks, cells: tuple, frame: RelationFrame,
                   params: RelationParams, hit_cells: tuple = ()) -> CellTracks:
    # a DSR stop confirmed now is dated at most dsr_window before a candidate onset up to
    # flicker_time old; keep that far back, and a little more for frame-time rounding
    horizon = frame.t - (params.dsr_window + params.flicker_time + params.merge_window) - 0.1
    frames = tuple(f for f in tracks.frames if f[0] >= horizon) + ((frame.t, frame.frame),)
    tracks = _debounce_cells(replace(tracks, frames=frames), cells, frame, params, hit_cells)
    return _close_columns(tracks, frame.t, params)


def step(state: ChainState, frame: RelationFrame, params: RelationParams) -> ChainState:
    """Advance the chain by one relation frame."""
    if frame.names != state.names:
        raise ValueError(f"frame objects {frame.names} differ from {state.names}")
    h = state.roles[_ROLE_INDEX["H"]]
    if not frame.visible[h]:
        cells = _close_columns(state.cells, frame.t, params)
        return state if cells is state.cells else replace(state, cells=cells)
    seen = state.seen | frame.visible
    touch, touch_raw, touch_since, since_frame, still, brief, events, new_hits = \
        _debounce_touch(state, frame, params.flicker_time)
    roles = list(state.roles)
    replay_onsets = [(h[0], None) for h in new_hits]  # as _assign_roles's (t, frame)
    _assign_roles(state, events, roles, replay_onsets)
    roles = tuple(roles)

    # Keep the frames back to the oldest touch change pending or confirmed now, or brief
    # touch not yet decided: confirmation comes on the first frame at least flicker_time
    # after the onset, which can be later than that (a frame period not dividing
    # flicker_time, e.g. 25 fps), and the replay below must reach back to the onset itself.
    onsets = [e[0] for e in events] + [float(s) for s in touch_since[np.isfinite(touch_since)]]
    onsets += [e[0] for e in brief]
    keep_from = min(onsets, default=frame.t)
    recent = [entry for entry in state.recent if entry[0].t >= keep_from - _EPS]
    # A hit's cells are told apart from flicker as long as one of them may still revert
    # (flicker_time after its end) or be recomputed.
    hits = tuple(h for h in state.hits + tuple(new_hits)
                 if h[1] >= min(keep_from, frame.t - params.flicker_time) - _EPS)
    tracks, replayed = state.cells, [frame]
    if replay_onsets:
        # Recompute the cells since the new role's touch or the hit began, as if known
        # from then on.
        onset = min(t for t, _ in replay_onsets)
        first = next((k for k, (f, _) in enumerate(recent) if f.t >= onset - _EPS), len(recent))
        if first < len(recent):
            tracks = recent[first][1]
            replayed = [f for f, _ in recent[first:]] + [frame]
            recent = recent[:first]
    hit_cells = _hit_cells(hits, roles)
    for past in replayed:
        recent.append((past, tracks))
        tracks = _advance_cells(tracks, column_cells(past, roles, seen), past, params,
                                hit_cells)
    return replace(state, roles=roles, seen=seen, touch=touch, touch_raw=touch_raw,
                   touch_since=touch_since, touch_since_frame=since_frame, cells=tracks,
                   hand_first=frame.t if state.hand_first is None else state.hand_first,
                   hand_last=frame.t, recent=tuple(recent), touch_still=still, brief=brief,
                   hits=hits)


def to_esec(state: ChainState, flush: bool = False, params: RelationParams | None = None) -> Esec:
    """The chain so far, with ``tot`` = the hand's time in view so far. ``flush`` also
    puts the changes still waiting for their column into columns: the end of an
    observation (no later change can join them)."""
    roles = {r: (None if idx is None else state.names[idx]) for r, idx in zip(ROLES, state.roles)}
    tot = None if state.hand_first is None else state.hand_last - state.hand_first
    columns = state.columns
    if flush:
        columns = _close_columns(state.cells, np.inf, params or RelationParams(),
                                 flush=True).columns
    return Esec(roles, columns, tot)
