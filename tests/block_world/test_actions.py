"""The ten block-world actions: seeded variants, stable event chains, recognised by the
committed library (through the real Diagram, with the geometry oracle)."""
import numpy as np
import pytest

from esec_drake.block_world.actions import ACTIONS
from esec_drake.diagrams.block_world import simulate_scene
from esec_drake.prediction.library import DEFAULT_LIBRARY, load_library
from esec_drake.prediction.predictor_core import predict


@pytest.fixture(scope="module")
def library():
    return load_library(DEFAULT_LIBRARY, "esec")


def sec_of(esec):
    return [c.tn for c in esec.sec().columns]


@pytest.mark.parametrize("action", sorted(ACTIONS))
def test_variants_keep_the_event_structure_and_are_recognised(action, library):
    chains = {v: simulate_scene(action, v, "oracle").esec for v in (0, 1, 2)}
    assert sec_of(chains[1]) == sec_of(chains[0]) == sec_of(chains[2])
    for v, esec in chains.items():
        assert predict(library, esec).action == action, f"{action} variant {v}"
    assert chains[0].roles["1"] is not None and 8.0 < chains[0].tot < 23.0


@pytest.mark.parametrize("action", sorted(ACTIONS))
def test_a_variant_is_reproducible_and_differs_from_others(action):
    a, b, c = (ACTIONS[action](v) for v in (5, 5, 6))
    names = a.names
    np.testing.assert_array_equal(a.choreography.boxes(names, 3.0), b.choreography.boxes(names, 3.0))
    assert a.duration == b.duration
    assert a.duration != c.duration or a.names != c.names
