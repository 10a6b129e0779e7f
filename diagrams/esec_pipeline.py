"""Builders for the perception -> Relations -> EsecAccumulator chain, and for replaying
a tracks file. Every scene (block world, robot cell) adds its front-end and chain here.

No ``from __future__ import annotations`` here: yaml_load_typed reads the annotations of
DepthNoiseConfig, which must stay types, not strings."""
import os
from dataclasses import dataclass

import numpy as np
from pydrake.geometry import MakeRenderEngineVtk
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.sensors import CameraConfig, RgbdSensor

from esec_drake.event_chain.esec_accumulator import EsecAccumulator
from esec_drake.event_chain.port_types import Esec
from esec_drake.event_chain.relation_params import RelationParams
from esec_drake.event_chain.relations import Relations
from esec_drake.perception.depth_segmentation import DepthNoise
from esec_drake.perception.geometry_oracle import GeometryOracle
from esec_drake.perception.object_perception import ObjectPerception
from esec_drake.perception.observations import View
from esec_drake.perception.track_source import TrackSource
from esec_drake.perception.tracks_file import Tracks

PERCEPTIONS = ("camera", "oracle")
# Mesa's software rasterizer (llvmpipe: this machine's EGL, and any machine's without a
# GPU) splits each render over one thread per core by default. For our 320x240 images the
# threads cost more than they save: with the rasterizing done in the rendering thread the
# robot cell ran 1.19x and the game 1.16x faster (docs/performance.md, 2026-12-25). Read when
# the first render makes its EGL context, so setting it before that is enough; a value
# the user set is kept.
RASTERIZER_THREADS = ("LP_NUM_THREADS", "0")


@dataclass
class DepthNoiseConfig:
    """Depth noise of the camera front-end: Gaussian ``sigma_m`` (m) on every depth,
    a ``dropout`` fraction of pixels without return, seeded per frame."""

    sigma_m: float = 0.0
    dropout: float = 0.0
    seed: int = 0


def camera_view(X_WC) -> View:
    """The ESEC view axes of a camera: its right, its forward direction projected on the
    table plane, and up."""
    R = X_WC.rotation().matrix()
    right = R[:, 0].copy()
    right[2] = 0.0
    right /= np.linalg.norm(right)
    up = np.array([0.0, 0.0, 1.0])
    forward = np.cross(up, right)
    return View(tuple(right), tuple(forward), tuple(up))


def add_perception(builder: DiagramBuilder, plant, scene_graph, config: CameraConfig,
                   perception: str, names, kinds, bodies: dict, noise: DepthNoiseConfig,
                   relations: RelationParams, prefix: str = "", sensor=None):
    """Add the perception front-end watching the scene through ``config``'s camera:
    "camera" (an RgbdSensor rendering depth + labels, then ObjectPerception) or "oracle"
    (GeometryOracle, no rendering). ``bodies`` maps every object id to its plant bodies;
    bodies of no object (a robot's arm, the other hand) are background. A second
    front-end on the same camera (another hand as H) passes that camera's ``sensor``;
    ``prefix`` keeps the systems' names apart.
    Returns (front-end system, sensor or None, the camera's View)."""
    if perception not in PERCEPTIONS:
        raise ValueError(f"unknown perception {perception!r}; valid: {', '.join(PERCEPTIONS)}")
    X_WC = config.X_PB.GetDeterministicValue() @ config.X_BC.GetDeterministicValue()
    color_camera, depth_camera = config.MakeCameras()
    intrinsics = depth_camera.core().intrinsics()
    if perception == "camera":
        if sensor is None:
            os.environ.setdefault(*RASTERIZER_THREADS)
            scene_graph.AddRenderer(config.renderer_name, MakeRenderEngineVtk(config.renderer_class))
            sensor = builder.AddNamedSystem(
                f"rgbd_sensor_{config.name}",
                RgbdSensor(scene_graph.world_frame_id(), X_WC, color_camera, depth_camera))
            builder.Connect(scene_graph.get_query_output_port(), sensor.query_object_input_port())
        label_to_row = {int(b.index()): row for row, n in enumerate(names) for b in bodies[n]}
        front_end = builder.AddNamedSystem(f"{prefix}object_perception", ObjectPerception(
            names, kinds, label_to_row, intrinsics, X_WC, min_points=relations.min_points,
            noise=DepthNoise(noise.sigma_m, noise.dropout, noise.seed)
            if (noise.sigma_m or noise.dropout) else None,
            frame_rate=config.fps))
        builder.Connect(sensor.depth_image_32F_output_port(), front_end.GetInputPort("depth_image"))
        builder.Connect(sensor.label_image_output_port(), front_end.GetInputPort("label_image"))
    else:
        specs = {n: [f"{plant.GetModelInstanceName(b.model_instance())}::{b.name()}"
                     for b in bodies[n]] for n in names}
        front_end = builder.AddNamedSystem(f"{prefix}geometry_oracle", GeometryOracle(
            plant, scene_graph, names, kinds, specs, camera=(intrinsics, X_WC),
            enclosure_tolerance=relations.touch_tolerance, frame_rate=config.fps))
        builder.Connect(scene_graph.get_query_output_port(), front_end.GetInputPort("query_object"))
    return front_end, sensor, camera_view(X_WC)


@dataclass
class EsecChain:
    """The two systems of the chain, as added to a builder."""

    relations: Relations
    accumulator: EsecAccumulator


def add_esec_chain(builder: DiagramBuilder, observations_port, names, kinds, view: View,
                   params: RelationParams, frame_rate: float, start_time: float = 0.0,
                   prefix: str = "") -> EsecChain:
    """Add Relations and EsecAccumulator fed by ``observations_port`` (``prefix`` keeps
    several chains' names apart)."""
    relations = builder.AddNamedSystem(
        f"{prefix}relations", Relations(names, kinds, view, params, frame_rate, start_time))
    accumulator = builder.AddNamedSystem(
        f"{prefix}esec_accumulator", EsecAccumulator(names, kinds, params, frame_rate, start_time))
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
    return chain.accumulator.final_esec(context)
