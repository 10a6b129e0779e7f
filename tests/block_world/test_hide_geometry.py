"""The nominal hide stays the paper's Figure 1 hide: variant 0's script is the one it
always was, and every hide variant grips the cover low on its side, arcs it over the
block and lowers it over the block onto the table (no simulation)."""
import numpy as np
import pytest

from esec_drake.block_world.actions import BLOCK_SIZE, COVER_SIZE, HIGH_LIFT, TIMINGS, hide
from esec_drake.event_chain.relation_params import RelationParams

# hide(0)'s hand path before the block world's variants were given their own style
# (0976e49): start, (t0, t1, delta) of each submovement, the grasp and the end
NOMINAL_START = (-0.44, -0.11, 0.40)
NOMINAL_MOVES = (
    (0.0, 3.0, (0.30, 0.10, -0.34)),      # the reach to the cover's side
    (4.2, 5.6, (0.0, 0.0, 0.058)),        # the rise (rim 18 mm over the block) ...
    (4.2, 5.7, (0.18, 0.0, 0.0)),         # ... with the travel over the block
    (5.3, 7.05, (0.0, 0.0, -0.050)),      # the lowering, before the rise ends
    (6.6, 7.8, (0.0, 0.0, -0.008)),       # the slow landing
    (9.0, 13.0, (-0.40, 0.0, 0.24)),      # the leave
)
NOMINAL_GRASP = (3.6, 8.4)
NOMINAL_END = 13.5


def test_variant_zero_is_the_nominal_figure1_hide_unchanged():
    act = hide(0)
    path = act.choreography.paths["hand"]
    np.testing.assert_allclose(path.start, NOMINAL_START, atol=1e-12)
    assert len(path.moves) == len(NOMINAL_MOVES)
    for m, (t0, t1, delta) in zip(path.moves, NOMINAL_MOVES):
        np.testing.assert_allclose((m.t0, m.t1), (t0, t1), atol=1e-12)
        np.testing.assert_allclose(m.delta, delta, atol=1e-12)
    (g,) = act.choreography.grasps
    assert g.obj == "cover"
    np.testing.assert_allclose((g.t_grasp, g.t_release), NOMINAL_GRASP, atol=1e-12)
    assert act.duration == pytest.approx(NOMINAL_END)
    assert act.style.grip == "side" and act.style.grip_height == pytest.approx(0.035)


def boxes(act, name, t):
    return act.choreography.boxes([name], t)[0]


def carry_times(act, n=400):
    g = act.choreography.grasps[0]
    return np.linspace(g.t_grasp, g.t_release, n)


@pytest.mark.parametrize("timing", sorted(TIMINGS))
@pytest.mark.parametrize("variant", [0, 1, 4, 13, 22, 29])
def test_grip_low_on_the_side_and_within_the_near_distance(variant, timing):
    """A side grip (the nominal one) is low; the nominal hide keeps the hand within the
    near distance of the table while it carries the cover, as in Figure 1 (other variants
    may lift it higher, as people do); a grip from above holds the cover by its top."""
    act = hide(variant, timing=timing)
    g = act.choreography.grasps[0]
    hand, cover = boxes(act, "hand", g.t_grasp), boxes(act, "cover", g.t_grasp)
    if act.style.grip == "top":
        for t in carry_times(act, 50):
            assert boxes(act, "hand", t)[2] == pytest.approx(boxes(act, "cover", t)[5])
        return
    assert hand[3] == pytest.approx(cover[0])              # the hand's +x face on the cover's -x side
    assert hand[2] < 0.5 * COVER_SIZE[2]                   # low: its bottom in the cover's lower half
    assert hand[2] >= 0.012                                # and clear of the table
    # while it carries the cover, the nominal hand's bottom stays within the near distance
    bottoms = [boxes(act, "hand", t)[2] for t in carry_times(act)]
    near = RelationParams().near_distance
    if variant == 0:
        assert max(bottoms) < near
    assert max(bottoms) < near + HIGH_LIFT


@pytest.mark.parametrize("timing", sorted(TIMINGS))
@pytest.mark.parametrize("variant", [0, 1, 4, 13, 22, 29])
def test_the_cover_arcs_over_the_block_and_comes_down_over_it(variant, timing):
    act = hide(variant, timing=timing)
    block = boxes(act, "block", 0.0)
    rims, overlapping = [], []
    for t in carry_times(act):
        c = boxes(act, "cover", t)
        over = np.all(np.minimum(c[3:5], block[3:5]) - np.maximum(c[:2], block[:2]) > 0)
        overlapping.append(over)
        rims.append(c[2])
    rims, overlapping = np.array(rims), np.array(overlapping)
    # it rises off the table, and it is over the block before it comes down again ...
    first_over = np.argmax(overlapping)
    assert rims[first_over] > BLOCK_SIZE[2]
    assert np.max(rims) > BLOCK_SIZE[2] + 0.012
    # ... in one arc: the rim goes up, then down, with no stop at the top
    top = int(np.argmax(rims))
    assert np.all(np.diff(rims[:top]) >= -1e-12) and np.all(np.diff(rims[top:]) <= 1e-12)
    # it ends resting on the table with the block inside it
    end = boxes(act, "cover", act.duration)
    assert end[2] == pytest.approx(0.0, abs=1e-12)
    assert np.all(end[:2] < block[:2]) and np.all(end[3:5] > block[3:5])
    assert end[5] > block[5]
    # all the while the hand holds the cover by its -x side wall, beside it (or on top)
    for t in carry_times(act, 50):
        if act.style.grip == "top":
            assert boxes(act, "hand", t)[2] == pytest.approx(boxes(act, "cover", t)[5])
        else:
            assert boxes(act, "hand", t)[3] == pytest.approx(boxes(act, "cover", t)[0])
