"""Builders for the Relations -> EsecAccumulator chain, and for replaying a tracks file."""
from __future__ import annotations

from dataclasses import dataclass

from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import Diagram, DiagramBuilder

from systems.esec_accumulator import EsecAccumulator
from systems.port_types import Esec, View
from systems.relation_params import RelationParams
from systems.relations import Relations
from systems.track_source import TrackSource
from systems.tracks_file import Tracks


@dataclass
class EsecChain:
    """The two systems of the chain, as added to a builder."""

    relations: Relations
    accumulator: EsecAccumulator


def add_esec_chain(builder: DiagramBuilder, observations_port, names, kinds, view: View,
                   params: RelationParams, frame_rate: float, start_time: float = 0.0) -> EsecChain:
    """Add Relations and EsecAccumulator fed by ``observations_port``."""
    relations = builder.AddNamedSystem(
        "relations", Relations(names, kinds, view, params, frame_rate, start_time))
    accumulator = builder.AddNamedSystem(
        "esec_accumulator", EsecAccumulator(names, kinds, params, frame_rate, start_time))
    builder.Connect(observations_port, relations.get_input_port(0))
    builder.Connect(relations.GetOutputPort("relations"), accumulator.get_input_port(0))
    return EsecChain(relations, accumulator)


def build_tracks_diagram(tracks: Tracks, params: RelationParams = RelationParams()):
    """TrackSource -> Relations -> EsecAccumulator; returns (diagram, chain)."""
    builder = DiagramBuilder()
    source = builder.AddNamedSystem("track_source", TrackSource(tracks))
    chain = add_esec_chain(builder, source.GetOutputPort("observations"), tracks.names,
                           tracks.kinds, tracks.view, params, tracks.fps,
                           float(tracks.times[0]))
    return builder.Build(), chain


def encode_tracks(tracks: Tracks, params: RelationParams = RelationParams()) -> Esec:
    """Replay ``tracks`` through the chain in a Simulator and return its ESEC."""
    diagram, chain = build_tracks_diagram(tracks, params)
    simulator = Simulator(diagram)
    simulator.get_mutable_context().SetTime(float(tracks.times[0]))
    simulator.Initialize()
    # Drake runs a periodic update that falls on the end time only when it steps past it.
    simulator.AdvanceTo(float(tracks.times[-1]) + 0.5 / tracks.fps)
    context = chain.accumulator.GetMyContextFromRoot(simulator.get_context())
    return chain.accumulator.GetOutputPort("esec").Eval(context)
