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


@pytest.fixture(scope="module")
def chains():
    """{action: {variant: Esec}} of variants 0-2, simulated once for the module."""
    cache = {}

    def get(action):
        if action not in cache:
            cache[action] = {v: simulate_scene(action, v, "oracle").esec for v in (0, 1, 2)}
        return cache[action]
    return get


def sec_of(esec):
    return [c.tn for c in esec.sec().columns]


@pytest.mark.parametrize("action", sorted(ACTIONS))
def test_variants_keep_the_event_structure(action, chains):
    """Variants differ in timing and style (pauses, speeds, grip, approach, strokes),
    not in what happens: their T/N events are the nominal variant's."""
    esecs = chains(action)
    assert sec_of(esecs[1]) == sec_of(esecs[0]) == sec_of(esecs[2])
    assert esecs[0].roles["1"] is not None
    for esec in esecs.values():
        assert 6.0 < esec.tot < 26.0


@pytest.mark.parametrize("action", sorted(ACTIONS))
def test_variants_are_recognised_by_the_committed_library(action, chains, library):
    """The nominal variant is recognised; the others are recognised or left unknown, never
    taken for another action (the study measures how many stay unknown: issue 12)."""
    for v, esec in chains(action).items():
        got = predict(library, esec).action
        assert got == action if v == 0 else got in (action, None), f"{action} variant {v}: {got}"


@pytest.mark.parametrize("action", sorted(ACTIONS))
def test_a_variant_is_reproducible_and_differs_from_others(action):
    a, b, c = (ACTIONS[action](v) for v in (5, 5, 6))
    names = a.names
    np.testing.assert_array_equal(a.choreography.boxes(names, 3.0), b.choreography.boxes(names, 3.0))
    assert a.duration == b.duration and a.style == b.style
    assert a.duration != c.duration or a.names != c.names


def test_a_glide_starts_at_speed_and_comes_to_rest():
    """The struck block's slide: at full speed (twice the mean) when let go, at rest at
    the end; a reach (min_jerk) starts and ends at rest. An unknown profile is refused."""
    from esec_drake.block_world.choreography import Submovement, SubmovementPath
    dt = 1e-4
    for profile, start_speed in (("glide", 2.0), ("min_jerk", 0.0)):
        path = SubmovementPath((0.0, 0.0, 0.0), (Submovement(1.0, 2.0, (1.0, 0.0, 0.0),
                                                             profile),))
        x = lambda t: path.at(t)[0]
        assert x(0.5) == 0.0 and x(1.0) == 0.0 and x(2.0) == pytest.approx(1.0)
        assert x(3.0) == pytest.approx(1.0)
        assert (x(1.0 + dt) - x(1.0)) / dt == pytest.approx(start_speed, abs=1e-3)
        assert (x(2.0) - x(2.0 - dt)) / dt == pytest.approx(0.0, abs=1e-3)
    with pytest.raises(ValueError, match="profile"):
        Submovement(0.0, 1.0, (1.0, 0.0, 0.0), "linear")
