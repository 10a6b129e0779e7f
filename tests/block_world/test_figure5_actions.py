"""The 35 actions of the paper's Figure 5 (esec_drake.block_world.figure5_actions):
every one of the caption is known, every new one builds in every variant, and in its
nominal variant (the geometry oracle) the chain has the roles and the events its name
says, in order."""
import numpy as np
import pytest

from esec_drake.block_world.actions import ACTIONS
from esec_drake.block_world.figure5_actions import (
    FIGURE5,
    NEW_ACTIONS,
    figure5_actions,
    known_actions,
)
from esec_drake.event_chain.port_types import PAIRS
from esec_drake.study.variants import train_variants


def test_the_caption_is_the_ten_and_the_new_ones():
    assert sorted(FIGURE5) == list(range(1, 36))
    assert set(FIGURE5.values()) == set(ACTIONS) | set(NEW_ACTIONS)
    assert not set(ACTIONS) & set(NEW_ACTIONS)
    assert figure5_actions() == list(FIGURE5.values())
    assert set(known_actions()) == set(FIGURE5.values())


@pytest.mark.parametrize("name", sorted(NEW_ACTIONS))
def test_every_variant_builds(name):
    durations = []
    for variant in list(range(30)) + train_variants(0, 20):
        act = NEW_ACTIONS[name](variant)
        assert act.action == name and act.variant == variant
        assert act.names[:2] == ("hand", "table")
        durations.append(act.duration)
        for regime in ("train", "shifted"):
            NEW_ACTIONS[name](variant, timing=regime)
    assert 5.0 < min(durations) and max(durations) < 40.0
    # natural variability: the durations spread
    assert np.std(durations) / np.mean(durations) > 0.05


def first(esec, pair, sub, value, after=-1):
    """Index of the first column after ``after`` where ``pair``'s ``sub`` cell reads
    ``value`` (None if there is none)."""
    i = PAIRS.index(pair)
    return next((k for k, c in enumerate(esec.columns)
                 if k > after and getattr(c, sub)[i] == value), None)


# per action: (roles 1, 2, 3; events that must happen in this order, each
# (pair, sub-table, value): the first column after the event before with that value)
EXPECTED = {
    "hit_flick": (("block", None, None), [("H,1", "tn", "T"), ("H,1", "tn", "N")]),
    "poke": (("block", None, None), [("H,1", "tn", "T"), ("H,1", "tn", "N")]),
    "bore_rub_rotate": (("drill", "block", None),
                        [("1,G", "tn", "N"), ("1,2", "tn", "T"), ("1,2", "tn", "N")]),
    "knead": (("dough", None, None), [("H,1", "tn", "T"), ("H,1", "tn", "N")]),
    "lever": (("bar", "block", None), [("1,2", "tn", "T"), ("2,G", "tn", "N")]),
    "push_from_x_to_y": (("block", "x", "y"), [("1,2", "tn", "N"), ("1,3", "tn", "T")]),
    "take_and_invert": (("block", None, None), [("1,G", "tn", "N"), ("1,G", "tn", "T")]),
    "pick_and_place": (("block", None, None), [("1,G", "tn", "N"), ("1,G", "tn", "T")]),
    "scratch": (("stick", "board", None), [("1,2", "tn", "T"), ("1,2", "dsr", "FMT")]),
    "scoop": (("spoon", "grain", "bowl"), [("1,2", "tn", "T"), ("1,3", "tn", "T"),
                                           ("2,3", "tn", "N"), ("2,G", "tn", "T")]),
    "draw": (("pencil", "paper", None), [("1,2", "tn", "T"), ("1,2", "dsr", "FMT")]),
    "push_down": (("block", "base", None), [("1,2", "tn", "N"), ("1,G", "tn", "T")]),
    "push_apart": (("block", "other", None), [("H,1", "tn", "T"), ("1,2", "tn", "N")]),
    "break_rip_off": (("whole", None, None), [("H,1", "tn", "T"), ("H,1", "tn", "X")]),
    "uncover_by_push": (("cover", "block", None), [("1,2", "tn", "T"), ("1,2", "tn", "N")]),
    "put_inside": (("block", "bowl", None), [("1,G", "tn", "N"), ("1,2", "tn", "T"),
                                             ("1,2", "tn", "A")]),
    "push_on_top": (("block", "board", None), [("1,2", "tn", "T"), ("1,G", "tn", "N")]),
    "push_together": (("block", "other", None), [("H,1", "tn", "T"), ("1,2", "tn", "T")]),
    "pour_to_ground_v1": (("cup", "liquid", None), [("1,2", "tn", "N"), ("2,G", "tn", "T")]),
    "pour_to_ground_v2": (("cup", "liquid", None), [("1,G", "tn", "N"), ("2,G", "tn", "T")]),
    "pour_to_cup_v1": (("cup", "liquid", "target"), [("1,2", "tn", "N"), ("2,3", "tn", "T"),
                                                     ("2,3", "tn", "A")]),
    "pour_to_cup_v2": (("cup", "liquid", None), [("1,2", "tn", "N"), ("1,2", "tn", "A")]),
    "push_over": (("block", None, None), [("H,1", "tn", "T"), ("H,1", "tn", "N")]),
    "squash": (("soft", None, None), [("H,1", "tn", "T"), ("H,1", "tn", "X")]),
    "rotate_align": (("block", "other", None), [("H,1", "tn", "T"), ("1,2", "tn", "T")]),
}


def test_every_new_action_has_its_expectation():
    assert set(EXPECTED) == set(NEW_ACTIONS)


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_the_nominal_chain_has_the_roles_and_events_of_the_name(name):
    from esec_drake.diagrams.block_world import simulate_scene
    esec = simulate_scene(name, 0, perception="oracle").esec
    roles, events = EXPECTED[name]
    assert (esec.roles["1"], esec.roles["2"], esec.roles["3"]) == roles
    at = []          # each event after the one before it
    for event in events:
        at.append(first(esec, *event, after=at[-1] if at else -1))
        assert at[-1] is not None, list(zip(events, at))
