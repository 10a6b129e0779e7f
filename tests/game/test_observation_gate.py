"""ObservationGate: a game step's chain sees the hand only inside the step's window."""
import numpy as np
from pydrake.common.value import AbstractValue

from esec_drake.event_chain.relation_params import RelationParams
from esec_drake.event_chain.relations_core import relation_frame
from esec_drake.game.observation_gate import ObservationGate, open_at, outside_window
from esec_drake.perception.observations import ObjectObservations

NAMES = ("hand", "table", "block")
KINDS = ("hand", "ground", "object")


def frame(t: float) -> ObjectObservations:
    """The hand touching a block on the table, every object with a point cloud."""
    boxes = np.array([[0.0, 0.0, 0.05, 0.05, 0.05, 0.10],     # hand, on the block
                      [-0.5, -0.5, -0.02, 0.5, 0.5, 0.0],     # table
                      [0.0, 0.0, 0.0, 0.05, 0.05, 0.05]])     # block
    clouds = tuple(np.column_stack([np.linspace(b[0], b[3], 9), np.linspace(b[1], b[4], 9),
                                    np.linspace(b[2], b[5], 9)]) for b in boxes)
    return ObjectObservations(t, int(round(30 * t)), NAMES, KINDS, boxes,
                              np.ones(3, bool), np.zeros(3, bool), clouds)


def gate_output(t: float, windows) -> ObjectObservations:
    gate = ObservationGate(1)
    context = gate.CreateDefaultContext()
    gate.get_input_port(0).FixValue(context, AbstractValue.Make(frame(t)))
    gate.get_input_port(1).FixValue(context, AbstractValue.Make(windows))
    return gate.GetOutputPort("observations").Eval(context)


def test_open_at_reads_a_window():
    assert not open_at(None, 1.0)
    assert not open_at((None, None), 1.0)
    assert not open_at((2.0, None), 1.0)
    assert open_at((0.5, None), 1.0)
    assert open_at((0.5, 1.0), 1.0)
    assert not open_at((0.5, 0.9), 1.0)


def test_inside_its_window_the_step_sees_the_frame_unchanged():
    observations = gate_output(1.5, ((0.0, 1.0), (1.0, 2.0)))
    assert observations is not None and observations.visible.all()
    np.testing.assert_array_equal(observations.boxes, frame(1.5).boxes)
    assert observations.clouds is not None


def test_outside_its_window_the_hand_is_unseen_and_the_clouds_are_dropped():
    for t, windows in ((0.5, ((0.0, 1.0), (1.0, 2.0))),   # before its start
                       (2.5, ((0.0, 1.0), (1.0, 2.0))),   # after its end
                       (0.5, ((0.0, None),))):            # not yet started (no window)
        observations = gate_output(t, windows)
        assert observations.visible.tolist() == [False, True, True]
        assert np.isnan(observations.boxes[0]).all()
        np.testing.assert_array_equal(observations.boxes[1:], frame(t).boxes[1:])
        assert observations.clouds is None


def test_a_closed_frame_leaves_the_objects_dsr_window_as_it_was():
    """The chain ignores frames without the hand; what the next frames' DSRs read of
    them (boxes, gaps, visibility of the other objects) is the same without clouds."""
    identity, params = np.eye(3), RelationParams()
    _, full = relation_frame(frame(0.5), (), identity, params)
    relations, closed = relation_frame(outside_window(frame(0.5)), (), identity, params)
    np.testing.assert_array_equal(closed.boxes[1:], full.boxes[1:])
    np.testing.assert_array_equal(closed.gaps[1:, 1:], full.gaps[1:, 1:])
    np.testing.assert_array_equal(closed.visible, [False, True, True])
    assert relations.touching[1, 2]  # the block on the table, by its box


def test_a_gate_passes_its_rows_under_the_chains_names():
    gate = ObservationGate(0, rows=(2, 1), names=("hand", "table"))
    context = gate.CreateDefaultContext()
    gate.get_input_port(0).FixValue(context, AbstractValue.Make(frame(0.5)))
    gate.get_input_port(1).FixValue(context, AbstractValue.Make(((0.0, None),)))
    observations = gate.GetOutputPort("observations").Eval(context)
    assert observations.names == ("hand", "table")
    assert observations.kinds == ("object", "ground")
    np.testing.assert_array_equal(observations.boxes, frame(0.5).boxes[[2, 1]])
    np.testing.assert_array_equal(observations.clouds[0], frame(0.5).clouds[2])


def test_rows_without_names_are_refused():
    import pytest
    with pytest.raises(ValueError, match="one name per row"):
        ObservationGate(0, rows=(0, 1))
    with pytest.raises(ValueError, match="one name per row"):
        ObservationGate(0, rows=(0, 1), names=("hand",))
