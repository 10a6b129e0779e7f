"""The ESEC relations between every pair of objects, in numpy (paper, Materials and Methods).

All functions take boxes already expressed in *view coordinates*: axis 0 = the camera's
right, axis 1 = forward (away from the camera), axis 2 = up (against gravity). The box
layout is ``[min0, min1, min2, max0, max1, max2]`` in metres.

Decisions where the paper is silent or garbled (each is tested in tests/event_chain/test_relations.py):

* Touching (T/N). Point clouds touch when some pair of points is within
  ``touch_tolerance`` (k-d tree); boxes farther apart than that are N without a cloud
  query. A box whose footprint (its extent across the two horizontal view axes) lies
  within another's and whose vertical gap to it is within the tolerance also touches:
  the paper's "covering is touching when the cup encloses the object", which a camera
  cannot see as point contact (between objects: not the ground, not the hand). So does a
  box lying on another one (footprints overlapping, boxes within the tolerance
  vertically, between objects): the contact is the upper object's underside, hidden
  from the camera, as for a knife across a block, whose edge on the block is seen
  neither from the front nor from above. Without clouds (tracks files, the geometry
  oracle) the box gap alone decides. An object resting on a support does not touch
  what the support rests on, however thin the support (``resting_on_support``: a block
  on a 5 mm board, a pencil on paper), unless its box reaches nearer to that (a block
  tilted half onto a board).
* SSR. The paper's exception conditions ("xmin > xmax and xmax < xmin") can never hold
  as written; we read them as "the boxes do not overlap along that axis". Every
  relation whose ordering condition holds is a candidate; the candidate with the largest
  shadow (overlap area of the facing box faces) wins, ties in the order Ab, Be, R, L,
  Ba, F. In(i, j) overrides them: i's footprint lies within j's and i's bottom within
  j's height (the paper's ymin(j) < ymax(i) <= ymax(j), with its y axis pointing down),
  e.g. a stick standing in a bowl; Sa(i, j) is In(j, i).
  When no candidate casts a shadow (boxes apart diagonally), boxes whose footprints do
  not overlap are lateral (Ar: Ab/Be need overlapping footprints, the exception
  conditions), others above or below by their centres. R, L, F, Ba are reported as Ar
  (Around); Ab, Be, Ar become To, Bo, ArT when touching. Boxes farther apart than ``near_distance`` are O.
* Bw, a three-object relation, follows the paper's formula: object k lies between i and
  j when its right-axis extent is within the gap between them and its up and forward
  extents are within the overlap of theirs (i and j not touching, none of them the
  ground). The pairs (k, i) and (k, j) then read Bw in place of a non-touching
  relation, in both orders: an ESEC row lists its roles in a fixed order, and "one of
  the two lies between the other and a third object" should show whichever comes first.
* DSR. Over the window (paper: 10 frames at 30 fps), with box-to-box distance delta and
  box centre displacement: touching pairs are MT (both moved more than
  ``stable_distance``, counting only the translation of its box, see ``rigid_shift``),
  HT (neither) or FMT (one); other pairs are GC / MA when delta
  shrank / grew by more than ``stable_distance``, else S; Q beyond ``near_distance``.
  The paper states the distance between box centres; we use the distance between the
  boxes, since the centre of a large ground moves relative to a hand gliding over it,
  which Figure 1 reads as S. The ground never moves by definition. The touch state
  used is the current one (the paper's Con1/Con2 ask it to hold over the window,
  which would report Q for a window after every touch event).
"""
from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from esec_drake.event_chain.port_types import RelationFrame
from esec_drake.event_chain.relation_params import RelationParams
from esec_drake.port_values import SharedWhenCopied

# Code tables. Raw directional relations before collapsing into Ar.
SSR_LABELS = ("Ab", "Be", "R", "L", "Ba", "F", "In", "Sa")
_AR = {"R", "L", "Ba", "F"}
_TOUCH_FORM = {"Ab": "To", "Be": "Bo", "Ar": "ArT"}
UP = 2


def to_view_boxes(boxes_world: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    """World AABBs (n, 6) -> AABBs in view coordinates (n, 6). NaN rows stay NaN.

    ``rotation`` has the view axes as rows. For views whose axes are world axes (the
    usual case) this is exact; otherwise it is the AABB of the rotated box.
    """
    lo, hi = boxes_world[:, :3], boxes_world[:, 3:]
    centre = 0.5 * (lo + hi) @ rotation.T
    half = 0.5 * (hi - lo) @ np.abs(rotation).T
    return np.concatenate([centre - half, centre + half], axis=1)


def axis_overlaps(b: np.ndarray) -> np.ndarray:
    """(n, n, 3) signed overlap per axis: positive = overlap length, negative = gap."""
    lo, hi = b[:, None, :3], b[:, None, 3:]
    return np.minimum(hi, b[None, :, 3:]) - np.maximum(lo, b[None, :, :3])


def box_gaps(overlaps: np.ndarray) -> np.ndarray:
    """(n, n) Euclidean distance between boxes (0 where they overlap or touch)."""
    return np.sqrt(np.sum(np.maximum(-overlaps, 0.0) ** 2, axis=2))


def footprint_within(b: np.ndarray, tol: float) -> np.ndarray:
    """(n, n) bool: the horizontal footprint of box i lies within that of box j (+tol)."""
    lo, hi = b[:, :2], b[:, 3:5]
    inside = (lo[:, None, :] >= lo[None, :, :] - tol) & (hi[:, None, :] <= hi[None, :, :] + tol)
    return inside.all(axis=2)


def _points_within(cloud: np.ndarray, columns: dict, key, lo: np.ndarray,
                   hi: np.ndarray) -> np.ndarray:
    """The points of ``cloud`` inside the box [lo, hi], one axis at a time: the first
    axis over the whole cloud, the others over what is left (a ground cloud has tens of
    thousands of points, a box takes a few hundred of them)."""
    if key not in columns:
        columns[key] = np.ascontiguousarray(cloud.T)
    xyz = columns[key]
    idx = np.flatnonzero((xyz[0] >= lo[0]) & (xyz[0] <= hi[0]))
    for axis in (1, 2):
        v = xyz[axis, idx]
        idx = idx[(v >= lo[axis]) & (v <= hi[axis])]
    return cloud[idx]


def resting_on_support(b: np.ndarray, visible: np.ndarray, is_object: np.ndarray,
                       tol: float, overlaps: np.ndarray) -> np.ndarray:
    """(n, n) symmetric bool: one of the two rests on a third object (``is_object``)
    that rests on the other. "i rests on j": footprints overlapping, i's bottom within
    ``tol`` of j's top and i the higher. i, resting on an object j that rests on k, is
    apart from k when its bottom is nearer j's top than k's top: a block tilted half onto
    a board, its back edge still on the table, has its box's bottom at the table and
    still touches it."""
    n = len(b)
    lo, hi = b[:, UP], b[:, 3 + UP]
    with np.errstate(invalid="ignore"):
        rests = ((overlaps[..., 0] > 0) & (overlaps[..., 1] > 0)
                 & (np.abs(lo[:, None] - hi[None, :]) <= tol) & (hi[:, None] > hi[None, :]))
    rests &= visible[:, None] & visible[None, :]
    np.fill_diagonal(rests, False)
    on_support = rests & is_object[None, :]
    if not on_support.any():  # most frames: nothing lies on an object
        return np.zeros((n, n), dtype=bool)
    # (i, j, k): i on support j, j on k, i's bottom nearer j's top than k's
    with np.errstate(invalid="ignore"):
        nearer = 2.0 * lo[:, None, None] > hi[None, :, None] + hi[None, None, :]
    apart = (on_support[:, :, None] & rests[None, :, :] & nearer).any(axis=1)
    return apart | apart.T


def touching_matrix(b: np.ndarray, visible: np.ndarray, clouds, kinds, params: RelationParams,
                    overlaps: np.ndarray | None = None) -> np.ndarray:
    """(n, n) symmetric bool touching matrix (diagonal False).

    ``clouds``: None, or a per-object sequence of (k, 3) point arrays (None for an object
    without points) in the frame of ``b`` (view coordinates): the points are cropped by
    the boxes before the k-d tree query, so both must be in one frame.
    """
    ov = axis_overlaps(b) if overlaps is None else overlaps
    tol = params.touch_tolerance
    with np.errstate(invalid="ignore"):
        gaps = box_gaps(ov)
    both = visible[:, None] & visible[None, :]
    np.fill_diagonal(both, False)
    within = footprint_within(b, tol)
    # the ground encloses nothing; the hand touches by contact only (a hand hovering over
    # a bowl does not touch it)
    covering = np.array([k == "object" for k in kinds])
    between_objects = both & covering[:, None] & covering[None, :]
    enclosed = (within | within.T) & (gaps <= params.enclosure_gap) & between_objects
    # One box lying on another (footprints overlapping, the vertical gap or overlap of
    # the boxes within tol): the contact is the upper object's underside, which the
    # camera cannot see (a knife across a block shows its top and its end face, not its
    # edge on the block), so the boxes decide.
    stacked = ((ov[..., 0] > 0) & (ov[..., 1] > 0) & (np.abs(ov[..., 2]) <= tol)
               & between_objects)
    enclosed |= stacked
    near = (gaps <= tol) & both
    # What rests on a support does not touch what the support rests on, however thin
    # the support (a block pushed onto a 5 mm board, a pencil on a sheet of paper),
    # although the boxes are within tol of each other.
    apart = resting_on_support(b, visible, covering, tol, ov)
    near &= ~apart
    enclosed &= ~apart
    if clouds is None:
        return near | enclosed
    touching = enclosed.copy()
    lo, hi = b[:, :3] - tol, b[:, 3:] + tol
    columns = {}  # per object: its cloud's coordinates as three contiguous arrays
    for i, j in zip(*np.nonzero(np.triu(near & ~enclosed))):
        ci, cj = clouds[i], clouds[j]
        if ci is None or cj is None:
            touching[i, j] = True  # boxes alone decide
            continue
        # Only points inside the other's box grown by tol can touch it: keeps the
        # k-d tree small even for a ground cloud of tens of thousands of points.
        pi = _points_within(ci, columns, i, lo[j], hi[j])
        pj = _points_within(cj, columns, j, lo[i], hi[i])
        if len(pi) and len(pj):
            dist, _ = cKDTree(pi).query(pj, k=1, distance_upper_bound=tol)
            touching[i, j] = bool(np.isfinite(dist).any())
    return touching | touching.T


def static_relations(b: np.ndarray, touching: np.ndarray, kinds, params: RelationParams,
                     overlaps: np.ndarray | None = None) -> np.ndarray:
    """(n, n) array of SSR strings; ssr[i, j] reads "i is <ssr> j". Diagonal is ''."""
    ov = axis_overlaps(b) if overlaps is None else overlaps
    lo, hi = b[:, :3], b[:, 3:]
    pos = np.maximum(ov, 0.0)
    # i on the positive side of j along each axis (paper: both min and max greater).
    greater = (lo[:, None, :] > lo[None, :, :]) & (hi[:, None, :] > hi[None, :, :])
    # Shadow along axis a: overlap area of the faces facing each other across a.
    shadow_axis = np.stack([pos[..., 1] * pos[..., 2], pos[..., 0] * pos[..., 2],
                            pos[..., 0] * pos[..., 1]], axis=2)
    # In(i, j): i's footprint within j's and i's bottom within j's height (the paper's
    # ymin(j) < ymax(i) <= ymax(j), its y pointing down): a stick standing in a bowl.
    # It overrides the directional relations; Sa(i, j) is In(j, i).
    # Its bottom must be clearly (touch_tolerance) below j's top, and the ground contains
    # nothing: a camera sees a table top some millimetres thick, and what rests on it or
    # on a box is on top, not in.
    container = np.array([k != "ground" for k in kinds])
    inside = (footprint_within(b, 0.0) & (lo[None, :, UP] <= lo[:, None, UP])
              & (lo[:, None, UP] < hi[None, :, UP] - params.touch_tolerance) & container[None, :])
    cand = np.stack([greater[..., 2], greater[..., 2].T, greater[..., 0], greater[..., 0].T,
                     greater[..., 1], greater[..., 1].T], axis=2)
    shadow = np.stack([shadow_axis[..., 2], shadow_axis[..., 2], shadow_axis[..., 0],
                       shadow_axis[..., 0], shadow_axis[..., 1], shadow_axis[..., 1]], axis=2)
    score = np.where(cand, shadow, -1.0)
    best = np.argmax(score, axis=2)                        # first index wins ties
    has_shadow = np.take_along_axis(score, best[..., None], axis=2)[..., 0] > 0.0

    # No shadow (boxes apart diagonally): Ab/Be need overlapping footprints (the paper's
    # exception conditions), so apart footprints are lateral (Ar, along the horizontal
    # axis of largest separation); overlapping ones are above or below by their centres.
    centre = 0.5 * (lo + hi)
    half = 0.5 * (hi - lo)
    dc = centre[:, None, :] - centre[None, :, :]
    separation = np.abs(dc) - (half[:, None, :] + half[None, :, :])
    lateral_axis = np.argmax(separation[..., :2], axis=2)
    lateral_pos = np.take_along_axis(dc, lateral_axis[..., None], axis=2)[..., 0] > 0
    apart = np.max(separation[..., :2], axis=2) > 0
    # axis 0 -> R/L (codes 2/3), axis 1 -> Ba/F (4/5); vertical -> Ab/Be (0/1)
    fallback = np.where(apart, np.array([2, 4])[lateral_axis] + (~lateral_pos).astype(int),
                        (dc[..., 2] <= 0).astype(int))
    code = np.where(has_shadow, best, fallback)
    code = np.where(inside, 6, np.where(inside.T, 7, code))      # In, Sa

    labels = np.array(SSR_LABELS, dtype=object)[code]
    labels = np.where(np.isin(labels, list(_AR)), "Ar", labels).astype(object)
    for plain, touch in _TOUCH_FORM.items():
        labels[(labels == plain) & touching] = touch

    between = between_pairs(b, touching, kinds)
    labels[between & ~touching] = "Bw"
    with np.errstate(invalid="ignore"):
        far = box_gaps(ov) > params.near_distance
    labels[far] = "O"
    np.fill_diagonal(labels, "")
    return labels


def between_pairs(b: np.ndarray, touching: np.ndarray, kinds) -> np.ndarray:
    """(n, n) bool: True at (k, i) and (k, j) when object k lies between i and j.

    The paper's formula: k's extent along the camera's right axis lies in the gap between
    i and j, and its up and forward extents lie within the overlap of theirs. i and j do
    not touch; the ground takes no part.
    """
    n = len(b)
    out = np.zeros((n, n), dtype=bool)
    if n < 3:
        return out
    eligible = np.array([k != "ground" for k in kinds]) & np.isfinite(b).all(axis=1)
    lo, hi = b[:, :3], b[:, 3:]
    # pairs (i, j), i < j, eligible, not touching
    ii, jj = np.nonzero(np.triu(~touching & eligible[:, None] & eligible[None, :], 1))
    if len(ii) == 0:
        return out
    gap_lo = np.minimum(hi[ii, 0], hi[jj, 0])
    gap_hi = np.maximum(lo[ii, 0], lo[jj, 0])
    inter_lo = np.maximum(lo[ii, 1:], lo[jj, 1:])
    inter_hi = np.minimum(hi[ii, 1:], hi[jj, 1:])
    k_ok = (eligible[None, :]
            & (lo[None, :, 0] >= gap_lo[:, None]) & (hi[None, :, 0] <= gap_hi[:, None])
            & np.all(lo[None, :, 1:] >= inter_lo[:, None, :], axis=2)
            & np.all(hi[None, :, 1:] <= inter_hi[:, None, :], axis=2))
    k_ok[np.arange(len(ii)), ii] = False
    k_ok[np.arange(len(ii)), jj] = False
    p, k = np.nonzero(k_ok)
    out[k, ii[p]] = True
    out[k, jj[p]] = True
    return out | out.T


def dynamic_relations(gap_now: np.ndarray, gap_past: np.ndarray, moved: np.ndarray,
                      touching: np.ndarray, params: RelationParams) -> np.ndarray:
    """(n, n) symmetric array of DSR strings over one window.

    ``gap_now`` / ``gap_past``: box-to-box distances now and one window ago; ``moved``:
    (n,) whether each object's box centre moved more than ``stable_distance``.
    """
    eps = params.stable_distance
    delta = gap_now - gap_past
    both = moved[:, None] & moved[None, :]
    one = moved[:, None] ^ moved[None, :]
    touch = np.where(both, "MT", np.where(one, "FMT", "HT"))
    apart = np.where(delta < -eps, "GC", np.where(delta > eps, "MA", "S"))
    out = np.where(touching, touch, apart).astype(object)
    with np.errstate(invalid="ignore"):
        out[~(gap_now <= params.near_distance)] = "Q"
    np.fill_diagonal(out, "")
    return out


class FrameSnapshot(SharedWhenCopied):
    """What the DSR window remembers of a past frame (view-coordinate boxes, gaps)."""

    __slots__ = ("t", "boxes", "gaps", "visible")

    def __init__(self, t, boxes, gaps, visible):
        self.t, self.boxes, self.gaps, self.visible = t, boxes, gaps, visible


def rigid_shift(before: np.ndarray, after: np.ndarray) -> np.ndarray:
    """(n,) length of the part of each box's change that is a translation.

    Per axis, a box that translates moves both its faces the same way; one that is
    partly occluded (or comes out of occlusion) moves only one face. The translation
    along an axis is taken as the smaller face shift when both move the same way, else 0,
    so an object disappearing behind a cover does not look as if it moved.
    """
    with np.errstate(invalid="ignore"):
        d_lo, d_hi = after[:, :3] - before[:, :3], after[:, 3:] - before[:, 3:]
        same = np.sign(d_lo) == np.sign(d_hi)
        shift = np.where(same, np.sign(d_lo) * np.minimum(np.abs(d_lo), np.abs(d_hi)), 0.0)
        return np.linalg.norm(shift, axis=1)


def window_start(history, t: float, window: float):
    """The newest remembered frame at least ``window`` seconds before t (else the oldest)."""
    chosen = None
    for snap in history:  # oldest first
        if snap.t <= t - window + 1e-9:
            chosen = snap
        else:
            break
    return chosen if chosen is not None else (history[0] if history else None)


def relation_frame(obs, history, rotation: np.ndarray, params: RelationParams,
                   with_hand_only: bool = False):
    """Relations of one ObjectObservations frame; returns (RelationFrame, FrameSnapshot).

    ``history`` holds the snapshots of earlier frames, oldest first (only those inside
    the DSR window are needed). ``with_hand_only``: a frame in which no hand is visible
    gets no relations (touching False, SSR and DSR ""), only its snapshot.
    """

    b = to_view_boxes(np.asarray(obs.boxes, dtype=float), rotation)
    visible = np.asarray(obs.visible, dtype=bool)
    ov = axis_overlaps(b)
    with np.errstate(invalid="ignore"):
        gaps = box_gaps(ov)
    snapshot = FrameSnapshot(obs.t, b, gaps, visible)
    if with_hand_only and not visible[[k == "hand" for k in obs.kinds]].any():
        n = len(obs.names)
        blank = np.full((n, n), "", dtype=object)
        frame = RelationFrame(obs.t, obs.frame, tuple(obs.names), tuple(obs.kinds), visible,
                              np.asarray(obs.destroyed, dtype=bool), np.zeros((n, n), bool),
                              blank, blank.copy())
        return frame, snapshot
    clouds = obs.clouds
    if clouds is not None and not np.array_equal(rotation, np.eye(3)):
        # World points into the view frame of the boxes (touching_matrix crops by box).
        clouds = tuple(None if c is None else np.asarray(c, dtype=float) @ rotation.T
                       for c in clouds)
    touching = touching_matrix(b, visible, clouds, obs.kinds, params, ov)
    ssr = static_relations(b, touching, obs.kinds, params, ov)
    past = window_start(history, obs.t, params.dsr_window)
    if past is None:
        past = snapshot
    moved = (rigid_shift(past.boxes, b) > params.stable_distance) & visible & past.visible
    moved &= np.array([k != "ground" for k in obs.kinds])
    dsr = dynamic_relations(gaps, past.gaps, moved, touching, params)
    frame = RelationFrame(obs.t, obs.frame, tuple(obs.names), tuple(obs.kinds), visible,
                          np.asarray(obs.destroyed, dtype=bool), touching, ssr, dsr, moved)
    return frame, snapshot


def trim_history(history: tuple, t: float, window: float) -> tuple:
    """Drop snapshots no longer needed for a window ending at or after t."""
    keep_from = 0
    for idx, snap in enumerate(history):
        if snap.t <= t - window + 1e-9:
            keep_from = idx
    return history[keep_from:]
