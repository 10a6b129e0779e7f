"""Every block-world script is physically sensible, checked on its boxes over the whole
script (tests/block_world/physics_check.py): no two bodies interpenetrate (the hand, the
objects' boxes and plates, the table), an object the hand does not hold rests on the
table or on what is under it (it neither floats nor sinks), and the hand touches what it
grasps and releases."""
import pytest

from esec_drake.block_world.actions import ACTIONS
from tests.block_world.physics_check import grip_gaps, penetrations, rest_errors

TOLERANCE = 1e-4  # m: the scripts meet exactly; this is rounding
# (timing, variant): the nominal and a few natural variants, and training and evaluation
# ids of the study (systems/study/variants.py) in the train and shifted regimes
CASES = [("natural", v) for v in (0, 1, 5, 13)] + [("train", 50000), ("shifted", 2), ("shifted", 100000)]


def check(action):
    deep = {pair: d for pair, d in penetrations(action, rate=30.0).items() if d > TOLERANCE}
    assert not deep, f"interpenetration (m): {deep}"
    off = {k: e for k, e in rest_errors(action).items() if abs(e) > TOLERANCE}
    assert not off, f"not resting on its support (m): {off}"
    gaps = {k: g for k, g in grip_gaps(action).items() if g > TOLERANCE}
    assert not gaps, f"the hand does not touch what it holds (m): {gaps}"


@pytest.mark.parametrize("timing,variant", CASES)
@pytest.mark.parametrize("name", sorted(ACTIONS))
def test_script_is_physically_sensible(name, timing, variant):
    check(ACTIONS[name](variant, timing=timing))
