"""Natural variability of the block world (issue 12, item 2): every variant is its own
demonstrator, drawn from its number, and the ``timing`` regimes draw pauses and speeds
from the ranges they promise. No simulation: the scripts' own data."""
import json

import numpy as np
import pytest

from esec_drake.block_world.actions import ACTIONS, TIMINGS, Variation
from esec_drake.resources import reference_file

VARIANTS = range(30)
STROKED = ("shake", "cut", "stir")
TOP_ALLOWED = ("hide", "take_down", "put_on_top", "shake", "uncover", "cut", "chop", "stir", "push")
SIDE_ONLY = ("lay",)


def table1():
    with open(reference_file("paper_tables.json")) as f:
        return json.load(f)["table1_human_demonstration"]


def actions(name, timing="natural", variants=VARIANTS):
    return [ACTIONS[name](v, timing=timing) for v in variants]


def samples(action, step=0.25):
    chor = action.choreography
    times = np.arange(0.0, chor.end, step)
    return np.stack([chor.boxes(action.names, t) for t in times])


# --- determinism -----------------------------------------------------------------------

@pytest.mark.parametrize("timing", sorted(TIMINGS))
@pytest.mark.parametrize("name", sorted(ACTIONS))
def test_a_variant_is_the_same_every_time_and_others_differ(name, timing):
    a, b, c = (ACTIONS[name](v, timing=timing) for v in (7, 7, 8))
    assert a.style == b.style and a.duration == b.duration
    np.testing.assert_array_equal(samples(a), samples(b))
    assert a.style != c.style and a.duration != c.duration


@pytest.mark.parametrize("name", sorted(ACTIONS))
def test_a_variant_keeps_its_geometry_and_style_across_timing_regimes(name):
    """The regimes draw only the timing: positions, sizes, grip and approach stay."""
    runs = {t: ACTIONS[name](11, timing=t) for t in TIMINGS}
    natural = runs["natural"]
    for timing, act in runs.items():
        assert act.style.timing == timing
        assert act.choreography.rest.keys() == natural.choreography.rest.keys()
        for obj, centre in natural.choreography.rest.items():
            np.testing.assert_array_equal(act.choreography.rest[obj], centre)
        assert (act.style.grip, act.style.grip_height, act.style.approach, act.style.strokes) == \
               (natural.style.grip, natural.style.grip_height, natural.style.approach, natural.style.strokes)


def test_an_unknown_timing_is_refused_with_the_valid_ones():
    with pytest.raises(ValueError, match="unknown timing 'quick'.*natural, train, shifted"):
        ACTIONS["push"](3, timing="quick")
    with pytest.raises(ValueError, match="unknown timing"):
        Variation("hide", 0, "Natural")


# --- durations spread like Table 1's ------------------------------------------------------

@pytest.mark.parametrize("name", sorted(ACTIONS))
def test_durations_spread_by_at_least_ten_percent(name):
    durations = np.array([a.duration for a in actions(name)])
    cv = durations.std() / durations.mean()
    assert cv >= 0.10, f"{name}: durations spread by {cv:.1%}"


@pytest.mark.parametrize("name", sorted(table1()))
def test_mean_duration_within_one_table1_sd_of_the_paper(name):
    ref = table1()[name]
    mean = np.mean([a.duration for a in actions(name)])
    assert abs(mean - ref["duration"]) <= ref["duration_sd"], f"{name}: {mean:.1f} s"


# --- what each regime draws ---------------------------------------------------------------

def within(value, ranges):
    return any(lo <= value <= hi for lo, hi in ranges)


@pytest.mark.parametrize("timing", sorted(TIMINGS))
@pytest.mark.parametrize("name", sorted(ACTIONS))
def test_pauses_and_speeds_lie_in_the_regimes_ranges(name, timing):
    regime = TIMINGS[timing]
    for act in actions(name, timing, range(1, 30)):
        style = act.style
        assert style.pauses and style.speeds
        for label, seconds in style.pauses:
            assert within(seconds, regime.pauses), (act.variant, label, seconds)
        for label, speed in style.speeds:
            assert within(speed, regime.speeds), (act.variant, label, speed)
        # one pause at every grasp and one at every release, then the phases' own
        labels = [label for label, _ in style.pauses]
        assert labels.count("grasp") == labels.count("release") == len(act.choreography.grasps)


@pytest.mark.parametrize("name", sorted(ACTIONS))
def test_the_natural_regime_covers_its_ranges(name):
    pauses = [s for a in actions(name) for _, s in a.style.pauses]
    speeds = [s for a in actions(name) for _, s in a.style.speeds]
    assert min(pauses) < 0.4 and max(pauses) > 1.2
    assert min(speeds) < 0.85 and max(speeds) > 1.25


@pytest.mark.parametrize("name", sorted(ACTIONS))
def test_shifted_pauses_and_speeds_are_outside_the_training_ranges_on_both_sides(name):
    (p_lo, p_hi), = TIMINGS["train"].pauses
    (s_lo, s_hi), = TIMINGS["train"].speeds
    styles = [a.style for a in actions(name, "shifted")]     # variant 0 too
    pauses = np.array([s for st in styles for _, s in st.pauses])
    speeds = np.array([s for st in styles for _, s in st.speeds])
    assert np.all((pauses < p_lo) | (pauses > p_hi))
    assert np.all((speeds < s_lo) | (speeds > s_hi))
    assert np.any(pauses < p_lo) and np.any(pauses > p_hi)
    assert np.any(speeds < s_lo) and np.any(speeds > s_hi)


@pytest.mark.parametrize("name", sorted(ACTIONS))
def test_the_hand_is_still_during_every_grasp_and_release_pause(name):
    """A pause is a real stop: the hand does not move during the hold around each grasp
    and release (the fingers close or open halfway through)."""
    for act in actions(name, "natural", range(0, 30, 5)):
        chor = act.choreography
        pauses = dict(grasp=[], release=[])
        for label, seconds in act.style.pauses:
            if label in pauses:
                pauses[label].append(seconds)
        for g, before, after in zip(chor.grasps, pauses["grasp"], pauses["release"]):
            for t, seconds in ((g.t_grasp, before), (g.t_release, after)):
                ends = [chor.pose(chor.hand, t + k * 0.5 * seconds)[1] for k in (-0.99, 0, 0.99)]
                np.testing.assert_allclose(ends[0], ends[2], atol=1e-9)


@pytest.mark.parametrize("name", STROKED)
def test_strokes_vary_from_two_to_six(name):
    counts = [a.style.strokes for a in actions(name)]
    assert set(counts) <= set(range(2, 7)) and len(set(counts)) >= 4


def test_shakes_vary_in_frequency_and_axis():
    styles = [a.style for a in actions("shake")]
    freqs = [s.frequency for s in styles]
    assert all(1.0 <= f <= 4.0 for f in freqs) and max(freqs) - min(freqs) > 2.0
    assert {s.axis for s in styles} == {"vertical", "horizontal"}
    # a stroke lasts 1/frequency: the shake's strokes fill strokes / frequency seconds
    for act in actions("shake", variants=range(1, 6)):
        hand = act.choreography.paths["hand"]
        strokes = [m for m in hand.moves if np.isclose(m.t1 - m.t0, 0.5 / act.style.frequency)]
        assert len(strokes) == 2 * act.style.strokes


@pytest.mark.parametrize("name", TOP_ALLOWED)
def test_grips_from_the_side_and_from_above_where_the_action_allows(name):
    assert {a.style.grip for a in actions(name)} == {"side", "top"}


@pytest.mark.parametrize("name", SIDE_ONLY)
def test_side_grip_only_where_the_action_needs_it(name):
    assert {a.style.grip for a in actions(name)} == {"side"}


@pytest.mark.parametrize("name", sorted(ACTIONS))
def test_approach_and_grip_height_vary(name):
    styles = [a.style for a in actions(name)]
    approach = np.array([s.approach for s in styles])
    assert np.ptp(approach[:, 2]) > 0.08                   # height
    azimuth = np.degrees(np.arctan2(approach[:, 1], -approach[:, 0]))
    assert np.ptp(azimuth) > 20.0                          # direction
    side = [s.grip_height for s in styles if s.grip == "side"]
    assert np.ptp(side) > 0.005


def test_variant_zero_is_nominal_in_the_natural_regime_only():
    for name in ACTIONS:
        style = ACTIONS[name](0).style
        assert style.tempo == 1.0 and all(s == 1.0 for _, s in style.speeds)
        shifted = ACTIONS[name](0, timing="shifted").style
        assert shifted.grip == style.grip and shifted.approach == style.approach
        assert all(s != 1.0 for _, s in shifted.speeds)


# --- bodies and where tools end up --------------------------------------------------------

HELD = {"hide": "cover", "cut": "knife", "chop": "knife", "take_down": "top", "put_on_top": "block",
        "shake": "block", "lay": "block", "push": "block", "uncover": "cover", "stir": "stick"}


@pytest.mark.parametrize("name", sorted(ACTIONS))
def test_hands_and_what_they_hold_differ_in_size(name):
    """Demonstrators' hands differ (4.5-8 cm), and so do the objects, heights included."""
    acts = actions(name)
    hands = np.array([a.choreography.sizes["hand"] for a in acts])
    assert np.all(hands[:, 0] == hands[:, 2]) and np.ptp(hands[:, 0]) > 0.025
    assert hands.min() >= 0.045 and hands.max() <= 0.08
    held = np.array([a.choreography.sizes[HELD[name]] for a in acts])
    assert np.ptp(held[:, 2]) > 0.015, f"{name}: the {HELD[name]}'s height spreads by {np.ptp(held[:, 2]):.3f} m"
    assert acts[0].choreography.sizes["hand"] == (0.05, 0.05, 0.05)


def end_and_start_xy(act, name):
    chor = act.choreography
    return chor.pose(name, chor.end)[1][:2], chor.pose(name, 0.0)[1][:2]


@pytest.mark.parametrize("name", ("cut", "chop", "stir"))
def test_tools_are_put_back_where_they_were_or_aside(name):
    tool = HELD[name]
    moved = [float(np.linalg.norm(np.subtract(*end_and_start_xy(a, tool)))) for a in actions(name)]
    back = [d for d in moved if d < 1e-6]
    assert 3 <= len(back) <= 27, moved                  # both ways, in some variants each
    assert min(d for d in moved if d >= 1e-6) > 0.05    # aside is beside the work
    assert moved[0] > 0.05                              # the nominal puts it aside
