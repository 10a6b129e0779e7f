"""Building an ESEC from relation frames, causally, one frame at a time (no Drake here).

Roles (docs/design.md section "Roles"), decided on touch events that persisted ``min_duration``:

* H is the hand, G the ground (given by the objects' kinds).
* 1 is the first object the hand touches.
* 2 is the first further object whose touching relation with 1 changes after that
  (it starts or stops touching 1: put_on_top, take_down, hide, push, cut, ...).
* 3 is the next further object that comes into contact with 1 or 2 after 2 exists.

A role's rows read U before the role exists. A pair with a destroyed object reads X, a
pair with an object that was seen but is not visible now reads A (all three sub-rows).
The chain exists while the hand is seen: frames without the hand leave it unchanged.

Columns: the 30 cells are computed every frame. A new column is made when the cells
differ from the last column *and* none has changed for ``min_duration``; a change that
does not persist that long is flicker and is dropped, and changes closer together than
that merge into one column. A column is stamped with the earliest onset among the cells
it changes (when each took the value it keeps), so it is known at least
``min_duration`` after its ``t``; one that brings a new role, up to twice that.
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


@dataclass(frozen=True)
class ChainState(SharedWhenCopied):
    """Everything the accumulator remembers (immutable: each frame makes a new one).

    ``touch`` is the debounced touching matrix used for roles; ``touch_raw`` /
    ``touch_since`` / ``touch_since_frame`` time a raw change until it is confirmed.
    ``roles`` holds the object index of H, 1, 2, 3, G (None while unassigned).
    ``raw`` is the current 30-cell state (T/N rows, then SSR, then DSR) and ``since``
    the (t, frame) at which each cell took its value.
    ``recent`` keeps the relation frames since the oldest touch change not yet confirmed
    (about the last ``min_duration``): a role is confirmed that long after its touch, and
    the cells since then are recomputed with it.
    """

    names: tuple[str, ...]
    kinds: tuple[str, ...]
    roles: tuple[int | None, ...]
    seen: np.ndarray
    touch: np.ndarray
    touch_raw: np.ndarray
    touch_since: np.ndarray
    touch_since_frame: np.ndarray
    columns: tuple[EsecColumn, ...] = ()
    raw: tuple | None = None
    since: tuple = ()
    hand_first: float | None = None
    hand_last: float | None = None
    recent: tuple = ()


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


def _debounce_touch(state: ChainState, frame: RelationFrame, min_duration: float):
    """Confirm raw touch changes that persisted ``min_duration``.

    Returns the new (touch, touch_raw, touch_since, touch_since_frame) and the confirmed
    events as (onset t, onset frame, i, j, now touching), oldest first. Pairs with an
    object out of sight keep their last raw value.
    """
    vis = frame.visible[:, None] & frame.visible[None, :]
    raw = np.where(vis, frame.touching, state.touch_raw)
    changed = raw != state.touch_raw
    since = np.where(changed, frame.t, state.touch_since)
    since_frame = np.where(changed, frame.frame, state.touch_since_frame)
    differs = raw != state.touch
    confirm = differs & (frame.t - since >= min_duration - _EPS)
    events = sorted((float(since[a, b]), int(since_frame[a, b]), int(a), int(b), bool(raw[a, b]))
                    for a, b in zip(*np.nonzero(np.triu(confirm, 1))))
    touch = np.where(confirm, raw, state.touch)
    since = np.where(differs & ~confirm, since, np.nan)
    return touch, raw, since, since_frame, events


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


def _track_cells(raw, since, cells, frame):
    """Update the cells and the onset of each one's value with one frame."""
    if raw is None:
        return cells, tuple((frame.t, frame.frame) for _ in cells)
    if cells == raw:
        return raw, since
    return cells, tuple(s if c == r else (frame.t, frame.frame)
                        for c, r, s in zip(cells, raw, since))


def step(state: ChainState, frame: RelationFrame, params: RelationParams) -> ChainState:
    """Advance the chain by one relation frame."""
    if frame.names != state.names:
        raise ValueError(f"frame objects {frame.names} differ from {state.names}")
    h = state.roles[_ROLE_INDEX["H"]]
    if not frame.visible[h]:
        return state
    seen = state.seen | frame.visible
    touch, touch_raw, touch_since, since_frame, events = _debounce_touch(
        state, frame, params.min_duration)
    roles = list(state.roles)
    role_onsets: list = []
    _assign_roles(state, events, roles, role_onsets)
    roles = tuple(roles)

    # Keep the frames back to the oldest touch change pending or confirmed now: confirmation
    # comes on the first frame at least min_duration after the onset, which can be later
    # than that (a frame period not dividing min_duration, e.g. 25 fps), and the replay
    # below must reach back to the onset itself.
    onsets = [e[0] for e in events] + [float(s) for s in touch_since[np.isfinite(touch_since)]]
    keep_from = min(onsets, default=frame.t)
    recent = tuple(f for f in state.recent if f.t >= keep_from - _EPS) + (frame,)
    raw, since = state.raw, state.since
    if role_onsets:
        # Replay the frames since the new role's touch began, as if known from then on.
        onset = min(role_onsets)[0]
        replayed = [f for f in recent if f.t >= onset - _EPS]
    else:
        replayed = [frame]
    for past in replayed:
        raw, since = _track_cells(raw, since, column_cells(past, roles, seen), past)

    columns = state.columns
    last = _cells_of(columns[-1]) if columns else None
    if raw != last and frame.t - max(t for t, _ in since) >= params.min_duration - _EPS:
        changed = [s for i, s in enumerate(since) if last is None or raw[i] != last[i]]
        t0, f0 = min(changed)
        n = len(PAIRS)
        columns = columns + (EsecColumn(t0, int(f0), raw[:n], raw[n:2 * n], raw[2 * n:]),)
    return replace(state, roles=roles, seen=seen, touch=touch, touch_raw=touch_raw,
                   touch_since=touch_since, touch_since_frame=since_frame, columns=columns,
                   raw=raw, since=since,
                   hand_first=frame.t if state.hand_first is None else state.hand_first,
                   hand_last=frame.t, recent=recent)


def _cells_of(column: EsecColumn) -> tuple:
    return column.tn + column.ssr + column.dsr


def to_esec(state: ChainState, final: bool = False) -> Esec:
    """The chain so far; ``final`` adds ``tot`` (hand's first to last appearance)."""
    roles = {r: (None if idx is None else state.names[idx]) for r, idx in zip(ROLES, state.roles)}
    tot = None
    if final and state.hand_first is not None:
        tot = state.hand_last - state.hand_first
    return Esec(roles, state.columns, tot)
