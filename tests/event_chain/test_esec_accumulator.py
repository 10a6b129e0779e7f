"""EsecAccumulator (esec_drake.event_chain.esec_accumulator) in a Diagram, against esec_core offline.

Scenario: a hand comes down onto a cube on a table, rests on it for 1 s and leaves.
"""
from __future__ import annotations

import numpy as np
import pytest
from pydrake.all import AbstractValue, DiagramBuilder, LeafSystem, Simulator

from esec_drake.event_chain import esec_core
from esec_drake.event_chain.esec_accumulator import EsecAccumulator
from esec_drake.event_chain.port_types import Esec, RelationFrame
from esec_drake.event_chain.relation_params import RelationParams
from esec_drake.event_chain.relations import Relations
from esec_drake.event_chain.relations_core import relation_frame, trim_history
from esec_drake.perception.observations import View
from esec_drake.perception.track_source import TrackSource
from esec_drake.perception.tracks_file import tracks_from_arrays

FPS = 30.0
PARAMS = RelationParams()
NAMES = ("hand", "table", "cube")
KINDS = ("hand", "ground", "object")
COUNT = 105  # 3.5 s
TOUCH = range(30, 60)  # frames in which the hand rests on the cube (1 s)


def encode_frames(frames, params: RelationParams = PARAMS, flush: bool = True) -> Esec:
    """The chain of a sequence of relation frames, offline: esec_core.step once per frame
    from the first frame's objects (what EsecAccumulator does), then the chain at the end
    of the observation (``flush``) or so far."""
    frames = list(frames)
    state = esec_core.initial_state(frames[0].names, frames[0].kinds)
    for f in frames:
        state = esec_core.step(state, f, params)
    return esec_core.to_esec(state, flush=flush, params=params)


def scenario_tracks():
    """Boxes (m): a 6 cm cube on the table; the hand, offset so that neither footprint
    lies within the other, descends to the cube's top, rests 1 s, rises again."""
    boxes = np.zeros((COUNT, 3, 6))
    boxes[:, 1] = [-0.5, -0.5, -0.02, 0.5, 0.5, 0.0]
    boxes[:, 2] = [0.0, 0.0, 0.0, 0.06, 0.06, 0.06]
    bottom = np.concatenate([np.linspace(0.30, 0.09, 30), np.full(30, 0.06),
                             np.linspace(0.09, 0.30, 30), np.full(COUNT - 90, 0.30)])
    boxes[:, 0] = np.stack([np.full(COUNT, 0.03), np.full(COUNT, 0.01), bottom,
                            np.full(COUNT, 0.09), np.full(COUNT, 0.07), bottom + 0.06], axis=1)
    return tracks_from_arrays(NAMES, KINDS, np.arange(COUNT) / FPS, boxes, fps=FPS)


def offline_frames(tracks):
    """The relation frames of every tracks frame, computed without Drake."""
    history, frames = (), []
    rotation = View().rotation()
    for k in range(tracks.frame_count):
        obs = tracks.observations(k)
        f, snapshot = relation_frame(obs, history, rotation, PARAMS)
        frames.append(f)
        history = trim_history(history + (snapshot,), obs.t, PARAMS.dsr_window)
    return frames


@pytest.fixture(scope="module")
def tracks():
    return scenario_tracks()


@pytest.fixture(scope="module")
def frames(tracks):
    frames = offline_frames(tracks)
    hand_cube = [bool(f.touching[0, 2]) for f in frames]
    assert [k for k, on in enumerate(hand_cube) if on] == list(TOUCH)  # the scenario
    return frames


class FrameSource(LeafSystem):
    """Test probe: outputs the scripted RelationFrame of the current time."""

    def __init__(self, frames, fps=FPS):
        super().__init__()
        self._frames, self._fps = frames, fps
        self.DeclareAbstractOutputPort("relations", lambda: AbstractValue.Make(frames[0]),
                                       self._Calc, prerequisites_of_calc={self.time_ticket()})

    def _Calc(self, context, output):
        k = int(np.floor(context.get_time() * self._fps + 1e-6))
        output.set_value(self._frames[min(max(k, 0), len(self._frames) - 1)])


def simulate(builder, accumulator, end):
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.Initialize()
    simulator.AdvanceTo(end)
    context = accumulator.GetMyContextFromRoot(simulator.get_context())
    return accumulator.final_esec(context), accumulator.chain_state(context), \
        accumulator.GetOutputPort("esec").Eval(context)


def counting_step(monkeypatch):
    """Wrap esec_core.step to log the frame index of every call."""
    log, step = [], esec_core.step

    def logged(state, frame, params):
        log.append(frame.frame)
        return step(state, frame, params)

    monkeypatch.setattr(esec_core, "step", logged)
    return log


# Timed updates at the boundary time run at the start of the next step, so advance half
# a frame past the last one to have every frame processed.
END = (COUNT - 1) / FPS + 0.5 / FPS


def test_the_offline_chain_of_the_scenario(frames):
    esec = encode_frames(frames, PARAMS)
    assert esec.roles == {"H": "hand", "1": "cube", "2": None, "3": None, "G": "table"}
    assert [c.tn[0] for c in esec.columns][:2] == ["U", "T"]
    assert esec.columns[-1].tn[0] == "N"
    # The touch is a column of its own, at its onset: the boxes come within the touch
    # tolerance (1 cm) a frame or two before the hand rests on the cube.
    touch = [c for c in esec.columns if c.tn[0] == "T"][0]
    assert 27 < touch.frame <= 30 and touch.t == pytest.approx(touch.frame / FPS)
    assert esec.tot == pytest.approx((COUNT - 1) / FPS)


def test_tracks_relations_accumulator_matches_encode_frames(tracks, frames, monkeypatch):
    log = counting_step(monkeypatch)
    builder = DiagramBuilder()
    source = builder.AddSystem(TrackSource(tracks))
    relations = builder.AddSystem(Relations(NAMES, KINDS, View(), PARAMS, FPS))
    accumulator = builder.AddSystem(EsecAccumulator(NAMES, KINDS, PARAMS, FPS))
    builder.Connect(source.get_output_port(), relations.get_input_port(0))
    builder.Connect(relations.GetOutputPort("relations"), accumulator.get_input_port(0))
    esec, _, _ = simulate(builder, accumulator, END)
    assert log == list(range(COUNT))  # every frame once, in order
    assert isinstance(esec, Esec)
    assert esec == encode_frames(frames, PARAMS)


def test_scripted_frames_match_encode_frames(frames, monkeypatch):
    log = counting_step(monkeypatch)
    builder = DiagramBuilder()
    source = builder.AddSystem(FrameSource(frames))
    accumulator = builder.AddSystem(EsecAccumulator(NAMES, KINDS, PARAMS, FPS))
    builder.Connect(source.get_output_port(), accumulator.get_input_port(0))
    esec, state, _ = simulate(builder, accumulator, END)
    assert log == list(range(COUNT))
    assert esec == encode_frames(frames, PARAMS)
    assert state.hand_last == pytest.approx((COUNT - 1) / FPS)


def test_updates_faster_than_the_frames_process_each_frame_once(frames, monkeypatch):
    log = counting_step(monkeypatch)
    builder = DiagramBuilder()
    source = builder.AddSystem(FrameSource(frames))
    accumulator = builder.AddSystem(EsecAccumulator(NAMES, KINDS, PARAMS, 3 * FPS))
    builder.Connect(source.get_output_port(), accumulator.get_input_port(0))
    esec, _, _ = simulate(builder, accumulator, END)
    assert log == list(range(COUNT))  # three updates per frame, one step per frame
    assert esec == encode_frames(frames, PARAMS)


@pytest.mark.parametrize("last", [10, 35, 36, 70])
def test_the_output_is_the_chain_so_far(frames, last):
    builder = DiagramBuilder()
    source = builder.AddSystem(FrameSource(frames))
    accumulator = builder.AddSystem(EsecAccumulator(NAMES, KINDS, PARAMS, FPS))
    builder.Connect(source.get_output_port(), accumulator.get_input_port(0))
    _, _, esec = simulate(builder, accumulator, (last + 0.5) / FPS)
    assert esec == encode_frames(frames[:last + 1], PARAMS, flush=False)
    assert esec.tot == pytest.approx(last / FPS)
    assert esec.roles["1"] == (None if last < 36 else "cube")  # confirmed at frame 36


def test_ports():
    accumulator = EsecAccumulator(NAMES, KINDS, PARAMS, FPS)
    assert accumulator.num_input_ports() == 1 and accumulator.num_output_ports() == 1
    assert accumulator.get_input_port(0).get_name() == "relations"
    assert accumulator.get_output_port(0).get_name() == "esec"
    context = accumulator.CreateDefaultContext()
    assert context.num_abstract_states() == 1
    assert accumulator.chain_state(context).columns == ()
    assert isinstance(accumulator.get_input_port(0).Allocate().get_value(), RelationFrame)
