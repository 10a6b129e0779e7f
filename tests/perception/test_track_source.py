"""TrackSource replays tracks on its ``observations`` port (esec_drake.perception.track_source)."""
from __future__ import annotations

import json

import numpy as np
import pytest
from pydrake.all import AbstractValue, DiagramBuilder, EventStatus, LeafSystem, Simulator

from esec_drake.perception.observations import ObjectObservations
from esec_drake.perception.track_source import TrackSource
from esec_drake.perception.tracks_file import load_tracks, tracks_from_arrays, tracks_to_json

NAMES = ("hand", "table", "cup")
KINDS = ("hand", "ground", "object")


def make_tracks(times):
    """The hand's box rises 1 cm a frame; the cup shows in odd frames only."""
    frame_count = len(times)
    boxes = np.full((frame_count, 3, 6), np.nan)
    lift = 0.01 * np.arange(frame_count)[:, None]
    boxes[:, 0] = np.array([0.1, 0.2, 0.5, 0.18, 0.28, 0.58]) + lift * [0, 0, 1, 0, 0, 1]
    boxes[:, 1] = [-0.5, -0.5, -0.02, 0.5, 0.5, 0.0]
    boxes[1::2, 2] = [0.0, 0.0, 0.0, 0.06, 0.06, 0.08]
    return tracks_from_arrays(NAMES, KINDS, times, boxes, fps=30.0)


def frame_of(observations: ObjectObservations, tracks) -> int:
    """The frame an output shows, read from its contents, not just its label."""
    k = observations.frame
    np.testing.assert_array_equal(observations.boxes, tracks.boxes[k])
    assert observations.t == tracks.times[k]
    return k


class FrameRecorder(LeafSystem):
    """Test probe: logs the frame on its input at every periodic publish.

    (The log is a Python list on purpose: it is test instrumentation, outside the
    systems under test.)
    """

    def __init__(self, prototype, period):
        super().__init__()
        self.log = []
        self._input = self.DeclareAbstractInputPort("observations",
                                                    AbstractValue.Make(prototype))
        self.DeclarePeriodicPublishEvent(period, 0.0, self._Record)

    def _Record(self, context):
        self.log.append((context.get_time(), self._input.Eval(context).frame))
        return EventStatus.Succeeded()


def test_ports_and_no_state():
    source = TrackSource(make_tracks(np.arange(4) / 30))
    assert source.num_output_ports() == 1 and source.num_input_ports() == 0
    assert source.get_output_port().get_name() == "observations"
    assert source.GetOutputPort("observations") is not None
    context = source.CreateDefaultContext()
    assert context.num_continuous_states() == 0
    assert context.num_discrete_state_groups() == 0
    assert context.num_abstract_states() == 0


@pytest.mark.parametrize("t, frame", [
    (0.0, 0), (0.04, 1), (0.05, 1), (0.1 - 1e-12, 3), (0.1 - 1e-6, 2), (0.25, 7),
    (0.3, 9), (5.0, 9)])
def test_output_in_a_diagram_at_several_times(t, frame):
    tracks = make_tracks(np.arange(10) / 30)  # 1/30 s frames
    builder = DiagramBuilder()
    source = builder.AddSystem(TrackSource(tracks))
    builder.ExportOutput(source.get_output_port(), "observations")
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.AdvanceTo(t)
    observations = diagram.GetOutputPort("observations").Eval(simulator.get_context())
    assert isinstance(observations, ObjectObservations)
    assert frame_of(observations, tracks) == frame
    np.testing.assert_array_equal(observations.visible, [True, True, frame % 2 == 1])


def test_every_frame_time_shows_that_frame():
    """At t = k/30 exactly (as a simulator clock reaches it) the output is frame k."""
    tracks = make_tracks(np.arange(30) / 30)
    source = TrackSource(tracks)
    context = source.CreateDefaultContext()
    for k in range(30):
        context.SetTime(k * (1 / 30))
        assert frame_of(source.get_output_port().Eval(context), tracks) == k


def test_before_the_first_frame_is_frame_zero():
    tracks = make_tracks([1.0, 2.0, 3.0])
    source = TrackSource(tracks)
    context = source.CreateDefaultContext()
    for t, frame in ((0.0, 0), (0.999, 0), (1.0, 0), (2.5, 1), (3.0, 2)):
        context.SetTime(t)
        assert frame_of(source.get_output_port().Eval(context), tracks) == frame


def test_downstream_system_sees_the_replay():
    tracks = make_tracks(np.arange(10) / 10)  # 0.0 .. 0.9 s
    builder = DiagramBuilder()
    source = builder.AddSystem(TrackSource(tracks))
    recorder = builder.AddSystem(FrameRecorder(tracks.observations(0), period=0.25))
    builder.Connect(source.get_output_port(), recorder.get_input_port())
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.AdvanceTo(tracks.times[-1])
    assert [frame for _, frame in recorder.log] == [0, 2, 5, 7]  # t = 0, .25, .5, .75


def test_contexts_are_independent_and_the_system_is_not_changed():
    tracks = make_tracks(np.arange(10) / 30)
    source = TrackSource(tracks)
    # Identities only: holding pydrake's internal attributes would upset its ref cycles.
    attributes = {name: id(value) for name, value in vars(source).items()}
    early, late = source.CreateDefaultContext(), source.CreateDefaultContext()
    early.SetTime(0.05)
    late.SetTime(0.2)
    port = source.get_output_port()
    assert (port.Eval(early).frame, port.Eval(late).frame) == (1, 6)
    early.SetTime(0.25)  # a new time invalidates the cached output
    assert port.Eval(early).frame == 7
    simulator = Simulator(source)
    simulator.AdvanceTo(0.3)
    assert {name: id(value) for name, value in vars(source).items()} == attributes


def test_replays_a_tracks_file_with_clouds(tmp_path):
    tracks = make_tracks(np.arange(4) / 30)
    path = tmp_path / "lift.json"
    path.write_text(json.dumps(tracks_to_json(tracks)))
    cloud = np.array([[0.01, 0.02, 0.03], [0.05, 0.05, 0.07]])
    np.savez(tmp_path / "lift.clouds.npz", **{"1/cup": cloud})
    source = TrackSource(load_tracks(path))
    context = source.CreateDefaultContext()
    context.SetTime(1 / 30)
    observations = source.get_output_port().Eval(context)
    np.testing.assert_array_equal(observations.clouds[2], cloud)
    assert observations.clouds[0] is None
    context.SetTime(2 / 30)
    assert source.get_output_port().Eval(context).clouds is None
