"""The scenario's ``timing`` field: passed to the action, checked, and part of the key
the study caches chains under (so that the regimes' chains never mix)."""
import dataclasses

import pytest

from esec_drake.block_world.actions import ACTIONS
from esec_drake.diagrams.block_world import SCENARIO, BlockWorldScenario, build_block_world, load_scenario
from esec_drake.study.chain_cache import chain_key, chain_scenario


def test_the_scene_file_reads_natural_and_a_run_can_ask_for_another_regime():
    assert load_scenario(SCENARIO).timing == "natural"
    assert BlockWorldScenario().timing == "natural"
    assert load_scenario(SCENARIO, timing="shifted").timing == "shifted"


@pytest.mark.parametrize("timing", ["natural", "train", "shifted"])
def test_build_block_world_plays_the_regimes_variant(timing):
    world = build_block_world(load_scenario(SCENARIO, action="stir", variant=4, perception="oracle",
                                            timing=timing))
    want = ACTIONS["stir"](4, timing=timing)
    assert world.action.style == want.style and world.action.duration == want.duration


def test_an_unknown_timing_is_refused_before_anything_is_built():
    scenario = dataclasses.replace(load_scenario(SCENARIO, perception="oracle"), timing="slow")
    with pytest.raises(ValueError, match="unknown timing 'slow'; valid: natural, train, shifted"):
        build_block_world(scenario)


def test_the_chain_cache_key_tells_the_regimes_apart():
    keys = {t: chain_key(chain_scenario("hide", 3, "oracle", timing=t))
            for t in ("natural", "train", "shifted")}
    assert keys["natural"] != keys["train"] != keys["shifted"] != keys["natural"]
    assert keys["shifted"]["scenario"]["timing"] == "shifted"
