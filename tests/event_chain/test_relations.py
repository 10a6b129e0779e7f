"""T/N, SSR and DSR between hand-built boxes (esec_drake.event_chain.relations_core and .relations).

Boxes are ``[xmin, ymin, zmin, xmax, ymax, zmax]`` in metres. Unless a test says otherwise
the view is the world: x = right, y = forward (away from the camera), z = up.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from esec_drake.event_chain.relation_params import RelationParams
from esec_drake.event_chain.relations import Relations
from esec_drake.event_chain.relations_core import (
    FrameSnapshot,
    between_pairs,
    dynamic_relations,
    relation_frame,
    rigid_shift,
    static_relations,
    to_view_boxes,
    touching_matrix,
    trim_history,
    window_start,
)
from esec_drake.perception.observations import ObjectObservations, View
from esec_drake.perception.track_source import TrackSource
from esec_drake.perception.tracks_file import tracks_from_arrays

P = RelationParams()
EYE = np.eye(3)
WINDOW = P.dsr_window  # 10 frames at 30 fps
GROUND_BOX = [-1.0, -1.0, -0.02, 1.0, 1.0, 0.0]


# --- helpers ------------------------------------------------------------------------------

def surface_cloud(box, step=0.005):
    """Points on the six faces of a box, ``step`` apart (a camera-like shell)."""
    box = np.asarray(box, float)
    lo, hi = box[:3], box[3:]
    axes = [np.linspace(lo[a], hi[a], max(2, int(round((hi[a] - lo[a]) / step)) + 1))
            for a in range(3)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    on_face = np.any(np.isclose(grid, lo) | np.isclose(grid, hi), axis=1)
    return grid[on_face]


def observe(boxes, kinds=None, visible=None, clouds=None, t=0.0, frame=0, names=None):
    boxes = np.asarray(boxes, float)
    n = len(boxes)
    kinds = tuple(kinds) if kinds is not None else ("object",) * n
    names = tuple(names) if names is not None else tuple(f"o{i}" for i in range(n))
    visible = np.ones(n, bool) if visible is None else np.asarray(visible, bool)
    return ObjectObservations(t, frame, names, kinds, boxes, visible, np.zeros(n, bool),
                              None if clouds is None else tuple(clouds))


def frame_of(boxes, kinds=None, visible=None, clouds=None, rotation=EYE):
    """The RelationFrame of a single frame (no history)."""
    return relation_frame(observe(boxes, kinds, visible, clouds), (), rotation, P)[0]


def touching_of(boxes, kinds=None, visible=None, clouds=None):
    b = np.asarray(boxes, float)
    n = len(b)
    kinds = kinds if kinds is not None else ("object",) * n
    visible = np.ones(n, bool) if visible is None else np.asarray(visible, bool)
    return touching_matrix(b, visible, clouds, kinds, P)


def raw_ssr(boxes, kinds=None, touching=None):
    """static_relations with an explicit touching matrix (none touch by default)."""
    b = np.asarray(boxes, float)
    n = len(b)
    kinds = kinds if kinds is not None else ("object",) * n
    touching = np.zeros((n, n), bool) if touching is None else np.asarray(touching, bool)
    return static_relations(b, touching, kinds, P)


def dsr_over(past_boxes, now_boxes, kinds=None, past_clouds=None, now_clouds=None):
    """The RelationFrame of ``now`` with ``past`` one DSR window earlier in the history."""
    obs0 = observe(past_boxes, kinds, clouds=past_clouds, t=0.0, frame=0)
    obs1 = observe(now_boxes, kinds, clouds=now_clouds, t=10 / 30, frame=10)
    _, snap0 = relation_frame(obs0, (), EYE, P)
    return relation_frame(obs1, (snap0,), EYE, P)[0]


def shifted(box, dx=0.0, dy=0.0, dz=0.0):
    return [box[0] + dx, box[1] + dy, box[2] + dz, box[3] + dx, box[4] + dy, box[5] + dz]


# --- view coordinates ---------------------------------------------------------------------

def test_to_view_boxes_permuted_view():
    """A camera looking along -x (right = +y, forward = -x): world axes swap, -x flips."""
    view = View(right=(0.0, 1.0, 0.0), forward=(-1.0, 0.0, 0.0), up=(0.0, 0.0, 1.0))
    world = np.array([[1.0, 2.0, 3.0, 4.0, 6.0, 9.0], [np.nan] * 6])
    got = to_view_boxes(world, view.rotation())
    np.testing.assert_allclose(got[0], [2.0, -4.0, 3.0, 6.0, -1.0, 9.0])
    assert np.isnan(got[1]).all()  # an invisible (NaN) row stays NaN


def test_to_view_boxes_rotated_view_is_aabb_of_rotated_box():
    """A view turned 45 degrees about up: the unit cube's view box is its rotated AABB."""
    c = s = math.sqrt(0.5)
    view = View(right=(c, s, 0.0), forward=(-s, c, 0.0), up=(0.0, 0.0, 1.0))
    got = to_view_boxes(np.array([[0.0, 0.0, 0.0, 1.0, 1.0, 1.0]]), view.rotation())
    r2 = math.sqrt(2.0)
    np.testing.assert_allclose(got[0], [0.0, -r2 / 2, 0.0, r2, r2 / 2, 1.0], atol=1e-12)


# --- touching -----------------------------------------------------------------------------

def test_box_gap_within_tolerance_touches():
    """Boxes side by side 8 mm apart (<= 1 cm tolerance), no clouds: T."""
    t = touching_of([[0, 0, 0, 0.05, 0.05, 0.05], [0.058, 0, 0, 0.1, 0.05, 0.05]])
    assert t[0, 1] and t[1, 0] and not t[0, 0]


def test_box_gap_over_tolerance_does_not_touch():
    """Boxes side by side 1.2 cm apart (> 1 cm tolerance), no clouds: N."""
    t = touching_of([[0, 0, 0, 0.05, 0.05, 0.05], [0.062, 0, 0, 0.1, 0.05, 0.05]])
    assert not t.any()


def test_clouds_touch():
    """Two shells 3 mm apart (clouds within tolerance): T by the k-d tree."""
    a, b = [0, 0, 0, 0.05, 0.05, 0.05], [0.053, 0, 0, 0.1, 0.05, 0.05]
    t = touching_of([a, b], clouds=[surface_cloud(a), surface_cloud(b)])
    assert t[0, 1] and t[1, 0]


def test_overlapping_boxes_with_apart_clouds_do_not_touch():
    """An L-shaped object and a block in its notch: the boxes overlap, the clouds are
    >= 3 cm apart, and neither footprint lies within the other's: N."""
    # L in the horizontal plane: a bar along x at y < 0.02 and one along y at x < 0.02.
    bar_x = surface_cloud([0, 0, 0, 0.10, 0.02, 0.02])
    bar_y = surface_cloud([0, 0, 0, 0.02, 0.10, 0.02])
    l_cloud = np.vstack([bar_x, bar_y])
    l_box = [0, 0, 0, 0.10, 0.10, 0.02]
    block = [0.05, 0.05, 0.0, 0.12, 0.12, 0.02]  # in the notch, sticking out in x and y
    boxes = [l_box, block]
    assert touching_of(boxes)[0, 1]  # boxes alone would say T
    t = touching_of(boxes, clouds=[l_cloud, surface_cloud(block)])
    assert not t[0, 1] and not t[1, 0]


def test_missing_cloud_falls_back_to_boxes():
    """Near boxes where one object has no cloud: the boxes alone decide (T)."""
    a, b = [0, 0, 0, 0.05, 0.05, 0.05], [0.058, 0, 0, 0.1, 0.05, 0.05]
    t = touching_of([a, b], clouds=[surface_cloud(a), None])
    assert t[0, 1]


def test_touching_from_clouds_does_not_depend_on_the_view():
    """Two shells 3 mm apart touch whichever way the camera looks (clouds are world
    points, boxes are view boxes: both must be compared in one frame)."""
    a, b = [0, 0, 0, 0.05, 0.05, 0.05], [0.053, 0, 0, 0.1, 0.05, 0.05]
    clouds = [surface_cloud(a), surface_cloud(b)]
    c = s = math.sqrt(0.5)
    for view in (View(), View(right=(0, 1, 0), forward=(-1, 0, 0), up=(0, 0, 1)),
                 View(right=(c, s, 0), forward=(-s, c, 0), up=(0, 0, 1))):
        f = frame_of([a, b], clouds=clouds, rotation=view.rotation())
        assert f.touching[0, 1], view
        assert f.ssr[0, 1] == "ArT", view


def test_enclosure_touches_with_clouds_apart():
    """A 4 cm block under a hollow cover whose footprint contains it, the cover's seen
    box 1.5 cm above the block (> touch_tolerance, < enclosure_gap): T although the
    clouds are 1.5 cm apart. At 2.5 cm (> enclosure_gap) it is N."""
    block = [0.04, 0.04, 0.0, 0.08, 0.08, 0.04]
    for gap, expect in ((0.015, True), (0.025, False)):
        cover = [0.0, 0.0, 0.04 + gap, 0.12, 0.12, 0.12]
        boxes = [block, cover]
        clouds = [surface_cloud(block), surface_cloud(cover)]
        assert touching_of(boxes, clouds=clouds)[0, 1] == expect, gap
        assert touching_of(boxes, clouds=clouds)[1, 0] == expect, gap
        assert touching_of(boxes)[0, 1] == expect, gap  # without clouds too


def test_enclosure_inside_cover_box_touches_with_clouds_apart():
    """A block fully inside a cover's box (the cover's walls and roof 2 cm from it): T."""
    block = [0.04, 0.04, 0.0, 0.08, 0.08, 0.04]
    cover = [0.02, 0.02, 0.0, 0.10, 0.10, 0.06]
    roof = surface_cloud([0.02, 0.02, 0.06, 0.10, 0.10, 0.06])
    assert touching_of([block, cover], clouds=[surface_cloud(block), roof])[0, 1]


def seen_from_front_above(box, step=0.005):
    """What a camera in front of and above a box sees of it: its top and front faces."""
    pts = surface_cloud(box, step)
    return pts[np.isclose(pts[:, 2], box[5]) | np.isclose(pts[:, 1], box[1])]


def test_a_box_lying_across_another_touches_with_clouds_apart():
    """A knife across a block (overhanging it front and back): the camera sees the
    knife's top and front end, the block's top beside it and its front, and the nearest
    points are 2.5 cm apart; the knife's edge on the block is hidden under it. The boxes
    lie one on the other (footprints overlap, no vertical gap): T. Lifted 1.5 cm: N."""
    block = [0.0, 0.0, 0.0, 0.06, 0.05, 0.04]
    for lift, expect in ((0.0, True), (0.003, True), (0.015, False)):
        knife = [0.0225, -0.025, 0.04 + lift, 0.0375, 0.075, 0.07 + lift]
        top = seen_from_front_above(block)  # less its points under the knife
        top = top[~((top[:, 0] > knife[0]) & (top[:, 0] < knife[3]) & np.isclose(top[:, 2], 0.04))]
        clouds = [top, seen_from_front_above(knife)]
        dist = np.min(np.linalg.norm(clouds[0][:, None] - clouds[1][None], axis=2))
        assert dist > P.touch_tolerance  # the clouds alone would say N
        t = touching_of([block, knife], clouds=clouds)
        assert t[0, 1] == t[1, 0] == expect, lift
        assert touching_of([block, knife])[0, 1] == expect, lift  # boxes alone agree


def test_lying_on_needs_overlapping_footprints_and_not_ground_or_hand():
    """Boxes one above the other but side by side (footprints apart) are decided by the
    clouds; so are an object on the ground and a hand on an object."""
    low = [0.0, 0.0, 0.0, 0.05, 0.05, 0.04]
    beside = [0.055, 0.0, 0.04, 0.10, 0.05, 0.08]    # 5 mm to the right, one storey up
    far_clouds = [surface_cloud(low)[:1] - 0.05, surface_cloud(beside)[:1] + 0.05]
    assert not touching_of([low, beside], clouds=far_clouds).any()
    on = [0.01, 0.01, 0.04, 0.04, 0.04, 0.08]
    for kinds in (("ground", "object"), ("object", "hand")):
        assert not touching_of([low, on], kinds=kinds, clouds=far_clouds).any(), kinds


@pytest.mark.parametrize("with_clouds", [False, True])
def test_what_rests_on_a_thin_support_does_not_touch_what_it_rests_on(with_clouds):
    """A block pushed onto a 5 mm board on the table, a pencil on a 2 mm sheet of
    paper: each touches its support, the support touches the table, and the upper one
    does not touch the table although its box is within the touch tolerance of it."""
    kinds = ("ground", "object", "object")
    for support, upper in (([0.0, 0.0, 0.0, 0.12, 0.10, 0.005],      # a board
                            [0.03, 0.02, 0.005, 0.08, 0.07, 0.055]),   # a block on it
                           ([0.0, 0.0, 0.0, 0.16, 0.12, 0.002],       # a sheet of paper
                            [0.05, 0.05, 0.002, 0.06, 0.06, 0.152])):  # a pencil upright
        boxes = [GROUND_BOX, support, upper]
        clouds = [surface_cloud(GROUND_BOX, 0.05), surface_cloud(support),
                  surface_cloud(upper)] if with_clouds else None
        t = touching_of(boxes, kinds=kinds, clouds=clouds)
        assert t[1, 2] and t[0, 1] and not t[0, 2], support
        assert (t == t.T).all()


def test_a_block_half_onto_a_board_still_touches_the_table():
    """Tilted half onto the board, the block's back edge is still on the table: its box
    reaches down to the table, below the board's top, so the table is the nearer."""
    block = [0.05, 0.02, 0.0, 0.11, 0.07, 0.052]
    board = [0.08, 0.0, 0.0, 0.20, 0.10, 0.005]
    t = touching_of([GROUND_BOX, board, block], kinds=("ground", "object", "object"))
    assert t[0, 2] and t[1, 2]
    # the same block held 5 mm over the table with nothing under it touches it (the
    # touch tolerance)
    hover = [0.05, 0.02, 0.005, 0.11, 0.07, 0.057]
    assert touching_of([GROUND_BOX, hover], kinds=("ground", "object"))[0, 1]


def test_ground_never_encloses():
    """An object 1.5 cm above a large ground box is N; the same box as an ordinary
    object (a large tray) would enclose it and touch."""
    obj = [0.0, 0.0, 0.015, 0.05, 0.05, 0.065]
    assert not touching_of([GROUND_BOX, obj], kinds=("ground", "object")).any()
    assert touching_of([GROUND_BOX, obj], kinds=("object", "object"))[0, 1]
    f = frame_of([GROUND_BOX, obj], kinds=("ground", "object"))
    assert not f.touching.any()
    assert f.ssr[1, 0] == "Ab" and f.ssr[0, 1] == "Be"


def test_invisible_objects_never_touch():
    """Overlapping boxes where one object is not visible (box kept, or NaN): N."""
    a, b = [0, 0, 0, 0.05, 0.05, 0.05], [0.02, 0.02, 0.0, 0.04, 0.04, 0.03]
    assert not touching_of([a, b], visible=[True, False]).any()
    assert not touching_of([a, b], visible=[False, True],
                           clouds=[surface_cloud(a), surface_cloud(b)]).any()
    assert not touching_of([a, [np.nan] * 6], visible=[True, False]).any()


# --- SSR ----------------------------------------------------------------------------------

A0 = [0.0, 0.0, 0.0, 0.05, 0.05, 0.05]  # the reference block j


def test_ssr_above():
    """A block 5 cm over another, footprints equal, not touching: Ab (and Be back)."""
    f = frame_of([shifted(A0, dz=0.10), A0])
    assert f.ssr[0, 1] == "Ab" and f.ssr[1, 0] == "Be"
    assert not f.touching[0, 1]


def test_ssr_below():
    """A block 5 cm under another, footprints partly overlapping: Be (and Ab back)."""
    f = frame_of([shifted(A0, dx=0.02, dz=-0.10), A0])
    assert f.ssr[0, 1] == "Be" and f.ssr[1, 0] == "Ab"


@pytest.mark.parametrize("offset", [(0.08, 0.0), (-0.08, 0.0), (0.0, 0.08), (0.0, -0.08)],
                         ids=["R", "L", "Ba", "F"])
def test_ssr_lateral_relations_are_around(offset):
    """A block 3 cm to the right / left / back / front of another, same height: the raw
    R, L, Ba, F are all reported as Ar, both ways."""
    f = frame_of([shifted(A0, dx=offset[0], dy=offset[1]), A0])
    assert f.ssr[0, 1] == "Ar" and f.ssr[1, 0] == "Ar"
    assert not f.touching[0, 1]


def test_ssr_top_and_bottom_when_touching():
    """A block resting on another (gap 0): To (and Bo back)."""
    f = frame_of([shifted(A0, dz=0.05), A0])
    assert f.touching[0, 1]
    assert f.ssr[0, 1] == "To" and f.ssr[1, 0] == "Bo"


def test_ssr_around_with_touch():
    """Blocks side by side, faces in contact: ArT both ways."""
    f = frame_of([shifted(A0, dy=0.05), A0])
    assert f.touching[0, 1]
    assert f.ssr[0, 1] == "ArT" and f.ssr[1, 0] == "ArT"


BOWL = [0.0, 0.0, 0.0, 0.20, 0.20, 0.10]


def test_ssr_inside():
    """A block in a bowl-like box: footprint within the bowl's and its bottom within the
    bowl's height (the paper's ymin(j) < ymax(i) <= ymax(j), y pointing down): In, also
    when touching and when it sticks out at the top (a stick standing in a bowl). A block
    whose bottom is at or above the bowl's top rests on it: To."""
    block = [0.05, 0.05, 0.01, 0.15, 0.15, 0.08]
    assert raw_ssr([block, BOWL])[0, 1] == "In"
    f = frame_of([block, BOWL])
    assert f.touching[0, 1] and f.ssr[0, 1] == "In"
    stick = [0.09, 0.09, 0.02, 0.11, 0.11, 0.20]
    assert frame_of([stick, BOWL]).ssr[0, 1] == "In"
    top = BOWL[5]
    on_top = [0.05, 0.05, top, 0.15, 0.15, top + 0.06]
    assert frame_of([on_top, BOWL]).ssr[0, 1] == "To"


def test_ssr_surround():
    """The bowl of test_ssr_inside around the block: Sa."""
    block = [0.05, 0.05, 0.01, 0.15, 0.15, 0.08]
    assert raw_ssr([block, BOWL])[1, 0] == "Sa"
    assert frame_of([block, BOWL]).ssr[1, 0] == "Sa"


def test_ssr_far_apart_is_null():
    """Blocks 11 cm apart (> near_distance 10 cm): O both ways; at 9 cm: Ar."""
    f = frame_of([shifted(A0, dx=0.16), A0])
    assert f.ssr[0, 1] == "O" and f.ssr[1, 0] == "O"
    f = frame_of([shifted(A0, dx=0.14), A0])
    assert f.ssr[0, 1] == "Ar"
    f = frame_of([shifted(A0, dx=0.08, dz=0.08), A0])  # diagonal: gap sqrt(2)*3 cm
    assert f.ssr[0, 1] == "Ar"
    f = frame_of([shifted(A0, dx=0.13, dz=0.13), A0])  # diagonal: gap sqrt(2)*8 cm
    assert f.ssr[0, 1] == "O"


REF = [0.0, 0.0, 0.0, 0.10, 0.10, 0.10]


def test_shadow_tie_break_above_wins():
    """A box overlapping REF shifted 2 cm right and 8 cm up: footprint overlap 8x10 cm
    beats the right-face overlap 10x2 cm, so Ab (To when touching), Be (Bo) back."""
    i = [0.02, 0.0, 0.08, 0.12, 0.10, 0.18]
    s = raw_ssr([i, REF])
    assert s[0, 1] == "Ab" and s[1, 0] == "Be"
    f = frame_of([i, REF])
    assert f.ssr[0, 1] == "To" and f.ssr[1, 0] == "Bo"


def test_shadow_tie_break_right_wins():
    """The same box shifted 8 cm right and 2 cm up: the facing side faces overlap 10x8 cm,
    more than the footprints' 2x10 cm, so Ar (ArT when touching) both ways."""
    i = [0.08, 0.0, 0.02, 0.18, 0.10, 0.12]
    s = raw_ssr([i, REF])
    assert s[0, 1] == "Ar" and s[1, 0] == "Ar"
    f = frame_of([i, REF])
    assert f.ssr[0, 1] == "ArT" and f.ssr[1, 0] == "ArT"


def test_shadow_exact_tie_prefers_above():
    """Shifted 5 cm right and 5 cm up: equal shadows; the order Ab before R decides."""
    i = [0.05, 0.0, 0.05, 0.15, 0.10, 0.15]
    s = raw_ssr([i, REF])
    assert s[0, 1] == "Ab" and s[1, 0] == "Be"


def test_no_shadow_diagonal_with_apart_footprints_is_around():
    """A block 5 cm right of and 5 cm above another (boxes apart diagonally, footprints
    apart): no shadow and no footprint overlap, so lateral: Ar, not Ab."""
    s = raw_ssr([shifted(A0, dx=0.10, dz=0.10), A0])
    assert s[0, 1] == "Ar" and s[1, 0] == "Ar"
    s = raw_ssr([shifted(A0, dy=-0.08, dz=-0.08), A0])  # in front and below
    assert s[0, 1] == "Ar" and s[1, 0] == "Ar"


def test_no_shadow_overlapping_footprints_decided_by_centres():
    """A cross: a bar along x and a bar along y, each nested in the other along one
    horizontal axis and the y-bar nested vertically in the x-bar: no relation's ordering
    holds, the footprints overlap, so the higher centre is Ab and the other Be."""
    x_bar = [0.0, 0.04, 0.0, 0.10, 0.06, 0.10]
    y_bar_high = [0.04, 0.0, 0.03, 0.06, 0.10, 0.09]   # centre z 0.06 > 0.05
    s = raw_ssr([x_bar, y_bar_high])
    assert s[1, 0] == "Ab" and s[0, 1] == "Be"
    y_bar_low = [0.04, 0.0, 0.01, 0.06, 0.10, 0.07]    # centre z 0.04 < 0.05
    s = raw_ssr([x_bar, y_bar_low])
    assert s[1, 0] == "Be" and s[0, 1] == "Ab"


# Between: i and j 9 cm apart along x, k in the gap, all on the ground.
BW_I = [0.0, 0.0, 0.0, 0.05, 0.10, 0.10]
BW_J = [0.14, 0.0, 0.0, 0.19, 0.10, 0.10]
BW_K = [0.07, 0.03, 0.02, 0.12, 0.07, 0.06]
BW_KINDS = ("object", "object", "object", "ground")


def test_between():
    """k in the x gap between i and j, within their y and z overlap: ssr[k,i] and
    ssr[k,j] are Bw; the ground under i and j takes no part."""
    f = frame_of([BW_I, BW_J, BW_K, GROUND_BOX], kinds=BW_KINDS)
    k, i, j, g = 2, 0, 1, 3
    assert f.ssr[k, i] == "Bw" and f.ssr[k, j] == "Bw"
    assert f.ssr[k, g] == "Ab" and f.ssr[i, g] == "To"  # k floats 2 cm over the ground
    assert f.ssr[i, j] == "Ar" and f.ssr[j, i] == "Ar"


def test_between_not_for_touching_pair():
    """The layout of test_between with i and j reported touching (as if linked by a bar
    the boxes do not show): k is not Bw of them, just Ar."""
    touching = np.zeros((3, 3), bool)
    touching[0, 1] = touching[1, 0] = True
    s = raw_ssr([BW_I, BW_J, BW_K], touching=touching)
    assert s[2, 0] == "Ar" and s[2, 1] == "Ar"
    assert not between_pairs(np.array([BW_I, BW_J, BW_K]), touching, ("object",) * 3).any()


def test_between_keeps_touching_relation():
    """k in the gap 5 mm from i (touching it) and 5 cm from j: ssr[k,i] stays ArT,
    ssr[k,j] is Bw."""
    k = [0.055, 0.03, 0.02, 0.09, 0.07, 0.06]
    f = frame_of([BW_I, BW_J, k])
    assert f.touching[2, 0] and not f.touching[2, 1]
    assert f.ssr[2, 0] == "ArT" and f.ssr[2, 1] == "Bw"


def test_between_ground_never_takes_part():
    """The same boxes with i, j or k labelled ground: no Bw anywhere."""
    boxes = [BW_I, BW_J, BW_K]
    for g in range(3):
        kinds = ["object"] * 3
        kinds[g] = "ground"
        s = frame_of(boxes, kinds=kinds).ssr
        assert "Bw" not in s, kinds


def test_between_not_when_sticking_out():
    """k in the x gap but sticking 2 cm above i and j's tops (or beyond their y
    extent): not Bw, just Ar."""
    for k in ([0.07, 0.03, 0.02, 0.12, 0.07, 0.12], [0.07, 0.03, 0.02, 0.12, 0.12, 0.06]):
        s = frame_of([BW_I, BW_J, k]).ssr
        assert s[2, 0] == "Ar" and s[2, 1] == "Ar", k


def test_between_not_outside_the_gap():
    """k overlapping i along x (not within the gap): not Bw."""
    k = [0.03, 0.03, 0.02, 0.08, 0.07, 0.06]
    assert "Bw" not in raw_ssr([BW_I, BW_J, k])


# --- DSR ----------------------------------------------------------------------------------

HAND = [0.0, 0.0, 0.05, 0.05, 0.05, 0.10]
CUP = [0.0, 0.0, 0.0, 0.05, 0.05, 0.05]
HCG = ("hand", "object", "ground")


def dyn(gap_now, gap_past, moved, touching):
    """dynamic_relations on one pair (2x2 matrices); returns dsr[0, 1]."""
    g_now = np.array([[0.0, gap_now], [gap_now, 0.0]])
    g_past = np.array([[0.0, gap_past], [gap_past, 0.0]])
    t = np.array([[False, touching], [touching, False]])
    out = dynamic_relations(g_now, g_past, np.asarray(moved, bool), t, P)
    assert out[0, 1] == out[1, 0] and out[0, 0] == ""
    return out[0, 1]


def test_dsr_move_together():
    """The hand holds the cup (touching) and both rise 3 cm over the window: MT; the
    cup leaves the ground, gap 0 -> 3 cm: MA."""
    assert dyn(0.0, 0.0, [True, True], True) == "MT"
    f = dsr_over([HAND, CUP, GROUND_BOX],
                 [shifted(HAND, dz=0.03), shifted(CUP, dz=0.03), GROUND_BOX], HCG)
    assert f.dsr[0, 1] == "MT" and f.dsr[1, 0] == "MT"
    assert f.dsr[1, 2] == "MA"


def test_dsr_halt_together():
    """The hand rests on the cup, nothing moves: HT (and the cup on the ground: HT)."""
    assert dyn(0.0, 0.0, [False, False], True) == "HT"
    f = dsr_over([HAND, CUP, GROUND_BOX], [HAND, CUP, GROUND_BOX], HCG)
    assert f.dsr[0, 1] == "HT" and f.dsr[1, 2] == "HT"


def test_dsr_fixed_move_together():
    """The hand slides 2 cm along the top of a fixed cup, touching it: FMT."""
    assert dyn(0.0, 0.0, [True, False], True) == "FMT"
    assert dyn(0.0, 0.0, [False, True], True) == "FMT"
    f = dsr_over([HAND, CUP, GROUND_BOX], [shifted(HAND, dx=0.02), CUP, GROUND_BOX], HCG)
    assert f.dsr[0, 1] == "FMT" and f.dsr[1, 2] == "HT"


def test_dsr_getting_close():
    """The hand comes from 6 cm to 3 cm above the cup (not touching): GC."""
    assert dyn(0.03, 0.06, [True, False], False) == "GC"
    f = dsr_over([shifted(HAND, dz=0.06), CUP, GROUND_BOX],
                 [shifted(HAND, dz=0.03), CUP, GROUND_BOX], HCG)
    assert f.dsr[0, 1] == "GC"


def test_dsr_moving_apart():
    """The hand goes from 3 cm to 6 cm above the cup: MA."""
    assert dyn(0.06, 0.03, [True, False], False) == "MA"
    f = dsr_over([shifted(HAND, dz=0.03), CUP, GROUND_BOX],
                 [shifted(HAND, dz=0.06), CUP, GROUND_BOX], HCG)
    assert f.dsr[0, 1] == "MA"


def test_dsr_stable():
    """The gap changes by less than 1 cm (5 -> 5.5 cm), or hand and cup move together
    5 cm without touching: S."""
    assert dyn(0.055, 0.05, [True, False], False) == "S"
    assert dyn(0.045, 0.05, [False, False], False) == "S"
    f = dsr_over([shifted(HAND, dz=0.05), CUP, GROUND_BOX],
                 [shifted(HAND, dz=0.055), CUP, GROUND_BOX], HCG)
    assert f.dsr[0, 1] == "S"
    f = dsr_over([shifted(HAND, dx=0.2, dz=0.05), shifted(CUP, dx=0.2, dz=0.2), GROUND_BOX],
                 [shifted(HAND, dx=0.25, dz=0.05), shifted(CUP, dx=0.25, dz=0.2), GROUND_BOX],
                 HCG)
    assert f.dsr[0, 1] == "S"


def test_dsr_far_is_q():
    """Boxes 12 cm apart now are Q, whatever the change (here 5 -> 12 cm, else MA)."""
    assert dyn(0.12, 0.05, [True, False], False) == "Q"
    assert dyn(0.12, 0.12, [False, False], False) == "Q"
    f = dsr_over([shifted(HAND, dz=0.05), CUP, GROUND_BOX],
                 [shifted(HAND, dz=0.12), CUP, GROUND_BOX], HCG)
    assert f.dsr[0, 1] == "Q" and f.ssr[0, 1] == "O"
    f = dsr_over([shifted(HAND, dz=0.12), CUP, GROUND_BOX],
                 [shifted(HAND, dz=0.05), CUP, GROUND_BOX], HCG)
    assert f.dsr[0, 1] == "GC"  # coming into the near zone counts


def test_dsr_ground_never_moves():
    """The ground's box shifts 3 cm (re-segmented) under a resting cup: still HT, and a
    cup sliding 3 cm on the ground is FMT, not MT."""
    moved_ground = shifted(GROUND_BOX, dx=0.03)
    f = dsr_over([HAND, CUP, GROUND_BOX], [HAND, CUP, moved_ground], HCG)
    assert f.dsr[1, 2] == "HT"
    far_hand = shifted(HAND, dx=0.5, dz=0.5)
    f = dsr_over([far_hand, CUP, GROUND_BOX],
                 [far_hand, shifted(CUP, dx=0.03), moved_ground], HCG)
    assert f.dsr[1, 2] == "FMT"


def test_dsr_occlusion_is_not_motion():
    """The hand rests on the cup while the cup's box loses 3 cm on one side (occluded):
    HT, not FMT."""
    occluded_cup = [0.0, 0.0, 0.0, 0.02, 0.05, 0.05]
    f = dsr_over([HAND, CUP, GROUND_BOX], [HAND, occluded_cup, GROUND_BOX], HCG)
    assert f.touching[0, 1] and f.dsr[0, 1] == "HT"


def test_dsr_without_history_is_static():
    """A first frame (no history) is its own past: touching pairs HT, others S."""
    f = frame_of([HAND, CUP, shifted(CUP, dx=0.08)])
    assert f.dsr[0, 1] == "HT" and f.dsr[1, 2] == "S" and f.dsr[0, 0] == ""


def test_rigid_shift():
    """A box that only shrinks from one side (occlusion) or grows from one side has
    zero shift; a translated box has its translation; a shrink plus a translation
    counts only the translation (the smaller face shift)."""
    box = np.array([0.0, 0.0, 0.0, 0.10, 0.10, 0.10])
    after = np.array([
        [0.04, 0.0, 0.0, 0.10, 0.10, 0.10],   # lost 4 cm on its left
        [0.0, 0.0, 0.0, 0.10, 0.10, 0.16],    # grew 6 cm on top
        [0.03, 0.0, 0.04, 0.13, 0.10, 0.14],  # translated (3, 0, 4) cm
        [0.02, 0.0, 0.0, 0.07, 0.10, 0.10],   # mixed: lo +2, hi -3 (shrinks both sides)
        [0.02, 0.0, 0.0, 0.15, 0.10, 0.10],   # lo +2, hi +5: translated 2 cm
        [np.nan] * 6,                          # gone
    ])
    got = rigid_shift(np.tile(box, (len(after), 1)), after)
    np.testing.assert_allclose(got, [0.0, 0.0, 0.05, 0.0, 0.02, 0.0], atol=1e-12)


# --- the window -----------------------------------------------------------------------

def snaps(count, fps=30.0):
    empty = np.zeros((0, 6))
    return tuple(FrameSnapshot(k / fps, empty, np.zeros((0, 0)), np.zeros(0, bool))
                 for k in range(count))


def test_window_start_picks_frame_one_window_back():
    """At frame 15 of a 30 fps history, the 10/30 s window starts at frame 5; between
    frames it is the newest one at least a window back; early, the oldest."""
    history = snaps(16)
    assert window_start(history, 15 / 30, WINDOW) is history[5]
    assert window_start(history, 15.5 / 30, WINDOW) is history[5]
    assert window_start(history[:16], 16 / 30, WINDOW) is history[6]
    assert window_start(history[:4], 3 / 30, WINDOW) is history[0]
    assert window_start((), 0.0, WINDOW) is None


def test_trim_history_keeps_window_start():
    """Trimming at frame 15 keeps frames 5..15; the next frame's window still starts
    inside what is kept."""
    history = snaps(16)
    kept = trim_history(history, 15 / 30, WINDOW)
    assert kept == history[5:]
    assert window_start(kept, 16 / 30, WINDOW) is history[6]
    assert trim_history(history[:3], 2 / 30, WINDOW) == history[:3]


# --- the Drake system -------------------------------------------------------------------

NAMES = ("hand", "table", "cup", "lid")
KINDS = ("hand", "ground", "object", "object")
FRAMES = 31


def make_tracks():
    """The hand descends onto the cup at 5 mm a frame from 10 cm above, then rests; the
    lid sits 8 cm beside the cup; the cup is hidden in frames 24..26."""
    boxes = np.empty((FRAMES, 4, 6))
    for k in range(FRAMES):
        height = max(0.10 - 0.005 * k, 0.0)
        boxes[k, 0] = shifted([0.0, 0.0, 0.05, 0.05, 0.05, 0.10], dz=height)
        boxes[k, 1] = GROUND_BOX
        boxes[k, 2] = CUP
        boxes[k, 3] = shifted(CUP, dx=0.13)
    boxes[24:27, 2] = np.nan
    return tracks_from_arrays(NAMES, KINDS, np.arange(FRAMES) / 30.0, boxes, fps=30.0)


def expected_frame(tracks, k):
    """relation_frame of frame k with frame k-10 (or 0) as its window start."""
    past = max(k - 10, 0)
    _, snap = relation_frame(tracks.observations(past), (), EYE, P)
    history = (snap,) if past < k else ()
    return relation_frame(tracks.observations(k), history, EYE, P)[0]


def assert_same(got, want):
    assert got.frame == want.frame and got.t == want.t
    assert got.names == want.names and got.kinds == want.kinds
    np.testing.assert_array_equal(got.visible, want.visible)
    np.testing.assert_array_equal(got.touching, want.touching)
    np.testing.assert_array_equal(got.ssr, want.ssr)
    np.testing.assert_array_equal(got.dsr, want.dsr)


def test_relations_system_matches_relation_frame():
    """TrackSource -> Relations: at each frame time (and between frames) the output is
    relation_frame of the current frame, with the frame one window back as DSR past."""
    tracks = make_tracks()
    builder = DiagramBuilder()
    source = builder.AddSystem(TrackSource(tracks))
    relations = builder.AddSystem(Relations(NAMES, KINDS))
    builder.Connect(source.get_output_port(), relations.get_input_port(0))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    rel_context = relations.GetMyContextFromRoot(context)
    port = relations.GetOutputPort("relations")
    simulator.Initialize()
    seen = {}
    for k in range(FRAMES):
        simulator.AdvanceTo(k / 30.0)
        got = port.Eval(rel_context)
        assert_same(got, expected_frame(tracks, k))
        seen[k] = got
        if k + 1 < FRAMES:
            simulator.AdvanceTo((k + 0.5) / 30.0)  # between frames: still frame k
            assert_same(port.Eval(rel_context), expected_frame(tracks, k))
    # The history matters: the descending hand is getting close to the cup ...
    h, c, lid = 0, 2, 3  # rows of hand, cup, lid (1 is the table)
    assert seen[12].dsr[h, c] == "GC" and seen[12].ssr[h, c] == "Ab"
    assert seen[12].dsr[c, lid] == "S" and seen[12].ssr[c, lid] == "Ar"
    # ... touches it at frame 20 and then halts on it (FMT while still moving).
    assert seen[20].touching[h, c] and seen[20].ssr[h, c] == "To"
    assert seen[20].dsr[h, c] == "FMT" and seen[30].dsr[h, c] == "HT"
    assert not seen[25].visible[c]


def test_a_frame_without_the_hand_gets_no_relations_but_feeds_the_dsr_window():
    """with_hand_only (what the Relations System asks for): a frame whose hand is not
    seen gets no relations, and its snapshot still dates the next frames' DSR as the
    full computation's does."""
    hidden = observe([HAND, CUP, GROUND_BOX], HCG, visible=[False, True, True], t=0.0)
    full, snap_full = relation_frame(hidden, (), EYE, P)
    blank, snap = relation_frame(hidden, (), EYE, P, with_hand_only=True)
    assert full.touching[1, 2] and not blank.touching.any()
    assert (blank.ssr == "").all() and (blank.dsr == "").all()
    assert np.array_equal(blank.visible, full.visible) and blank.t == full.t
    assert np.array_equal(snap.boxes, snap_full.boxes) and np.array_equal(snap.gaps, snap_full.gaps)
    now = observe([shifted(HAND, dz=0.03), shifted(CUP, dz=0.03), GROUND_BOX], HCG,
                  t=10 / 30, frame=10)
    after = relation_frame(now, (snap,), EYE, P, with_hand_only=True)[0]
    assert after.dsr[1, 2] == relation_frame(now, (snap_full,), EYE, P)[0].dsr[1, 2] == "MA"
    assert after.touching[0, 1]
