"""The block world (the paper's VR study, re-created) as one Drake Diagram.

    ScriptedMotion -> MultibodyPositionToGeometryPose -> SceneGraph
    SceneGraph -> RgbdSensor -> ObjectPerception  \\
    SceneGraph -> GeometryOracle                   >-> Relations -> EsecAccumulator
                                 (one of the two) /
    SceneGraph -> MeshcatVisualizer (optional recording)
    observations -> ObservationLog (optional: the frames, for a tracks file)

The MultibodyPlant only holds the models (the table from model directives, the blocks
made from their per-variant specification) and is not simulated:
the block world's objects move because a human-like script says so, as the VR actions
replayed recorded human motion. A scenario is a typed YAML file read with
``yaml_load_typed`` (sequences/scenes/*.yaml).
"""

import dataclasses
import os
import time
from dataclasses import dataclass, field

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import (
    Meshcat,
    MeshcatParams,
    MeshcatVisualizer,
    MeshcatVisualizerParams,
    Role,
    SceneGraph,
)
from pydrake.multibody.parsing import LoadModelDirectives, Parser, ProcessModelDirectives
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.rendering import MultibodyPositionToGeometryPose
from pydrake.systems.sensors import CameraConfig, RgbdSensor

from esec_drake.block_world.actions import (
    BOX,
    CONTAINER,
    COVER,
    TIMINGS,
    WALL,
    BlockWorldAction,
)
from esec_drake.block_world.figure5_actions import known_actions
from esec_drake.block_world.scripted_motion import ScriptedMotion
from esec_drake.diagrams.esec_pipeline import (
    PERCEPTIONS,
    DepthNoiseConfig,
    EsecChain,
    add_esec_chain,
    add_perception,
)
from esec_drake.event_chain.port_types import Esec
from esec_drake.event_chain.relation_params import RelationParams
from esec_drake.output_files import atomic_path, write_text
from esec_drake.perception.observations import ObjectObservations, View
from esec_drake.perception.tracks_file import Tracks, tracks_from_arrays
from esec_drake.resources import models_folder, resolve_model_url, scene_file
from esec_drake.scenario_files import load_typed

SCENARIO = scene_file("scenes/block_world.yaml")
SCENES = tuple(sorted(known_actions()))  # every action is a scene of the block world
# Where a recording's viewer starts (world frame, metres): in front of the table, to the
# right of the depth camera and a little higher, looking at the centre of the table top
# (the world origin; the table is 0.6 m x 0.5 m).
RECORDING_CAMERA = (0.25, -0.55, 0.38)
RECORDING_TARGET = (0.0, 0.0, 0.0)


def local_meshcat() -> Meshcat:
    """A Meshcat server for recordings that listens on this machine only (localhost):
    a simulation's viewer is not served to the network."""
    return Meshcat(MeshcatParams(host="localhost"))


def frame_scene(meshcat: Meshcat, camera, target) -> None:
    """Point the viewer's camera from ``camera`` at ``target`` (world frame, metres);
    a saved recording (StaticHtml) opens with this view."""
    meshcat.SetCameraPose(np.asarray(camera, dtype=float), np.asarray(target, dtype=float))
    # the viewer's own grid and axes are not part of the scene
    meshcat.SetProperty("/Grid", "visible", False)
    meshcat.SetProperty("/Axes", "visible", False)


@dataclass
class BlockWorldScenario:
    """What to simulate: an action variant, its scene, the camera and the front-end.

    ``directives`` is a model-directives file (the table), a path or a ``package://``
    URL (``esec_models`` is the package's own models folder);
    ``camera`` is
    Drake's own ``CameraConfig`` (the ESEC's left/right/front/back are its axes);
    ``perception`` is "camera" (render depth + labels, segment) or "oracle" (boxes from
    SceneGraph geometry, no rendering); ``timing`` is the range the variant's pauses and
    phase speeds are drawn from (``esec_drake.block_world.actions.TIMINGS``: "natural",
    "train" or "shifted").
    """

    action: str = "hide"
    variant: int = 0
    timing: str = "natural"
    directives: str = "package://esec_models/block_world/table.dmd.yaml"
    perception: str = "camera"
    camera: CameraConfig = field(default_factory=CameraConfig)
    noise: DepthNoiseConfig = field(default_factory=DepthNoiseConfig)
    relations: RelationParams = field(default_factory=RelationParams)


def load_scenario(path: str, **overrides) -> BlockWorldScenario:
    """Read a scenario YAML file (typed; ScenarioError, one line naming file and field,
    on a mistake in it) and apply keyword overrides."""
    scenario = load_typed(BlockWorldScenario, path)
    return dataclasses.replace(scenario, **overrides)


@dataclass
class BlockWorld:
    """A built block-world Diagram and the handles a runner needs."""

    diagram: object
    plant: MultibodyPlant
    scene_graph: SceneGraph
    action: BlockWorldAction
    chain: EsecChain
    meshcat: "Meshcat | None"
    visualizer: "MeshcatVisualizer | None"
    sensor: "RgbdSensor | None"
    view: View = View()                        # the camera's axes (the chain's L/R/F/Ba)
    log: "ObservationLog | None" = None        # with keep_observations


class ObservationLog(LeafSystem):
    """Keeps every frame a perception front-end puts out: input ``observations``
    (ObjectObservations), read by a periodic publish event at ``frame_rate`` Hz from
    t = 0, the times the chain's updates read it. The frames go to a Python list, not to
    the context (``frames()``); a Diagram with a log is simulated once.

    Only diagrams that export their tracks have one: it adds no work to the frame (the
    front-end's output is cached and the chain reads the same value)."""

    def __init__(self, model_value: AbstractValue, frame_rate: float):
        super().__init__()
        self.DeclareAbstractInputPort("observations", model_value)
        self.DeclarePeriodicPublishEvent(1.0 / frame_rate, 0.0, self._Record)
        self._frames: list[ObjectObservations] = []

    def _Record(self, context):
        obs = self.get_input_port(0).Eval(context)
        if not self._frames or obs.t > self._frames[-1].t + 1e-12:
            self._frames.append(obs)

    def frames(self) -> list[ObjectObservations]:
        return list(self._frames)


def observed_tracks(frames, view: View, fps: float, before: float | None = None) -> Tracks:
    """The frames of an ObservationLog as Tracks (boxes in metres, world frame, NaN where
    not visible; ``destroyed`` marks; no point clouds), those with ``t < before`` only:
    a simulation that ends at ``before`` runs no update there, so its chain never saw
    that frame."""
    if before is not None:
        frames = [f for f in frames if f.t < before]
    if not frames:
        raise ValueError("no observed frames to make tracks of")
    first = frames[0]
    boxes = np.stack([np.where(f.visible[:, None], f.boxes, np.nan) for f in frames])
    return tracks_from_arrays(first.names, first.kinds, np.array([f.t for f in frames]),
                              boxes, view=view, fps=fps,
                              destroyed=np.stack([np.asarray(f.destroyed, bool) for f in frames]),
                              path="<simulated scene>")


def _plate(name: str, size, centre, rgba) -> str:
    geometry = f"<geometry><box><size>{size[0]:.6f} {size[1]:.6f} {size[2]:.6f}</size></box></geometry>"
    pose = f"<pose>{centre[0]:.6f} {centre[1]:.6f} {centre[2]:.6f} 0 0 0</pose>"
    colour = " ".join(f"{c:g}" for c in rgba)
    return (f'<visual name="{name}_visual">{pose}{geometry}<material><diffuse>{colour}</diffuse>'
            f'</material></visual><collision name="{name}_collision">{pose}{geometry}</collision>')


def block_sdf(obj) -> str:
    """SDFormat for one block-world object: a solid box, an open-bottom cover or an
    open-top container (walls ``WALL`` thick), its body origin at its box centre."""
    sx, sy, sz = obj.size
    w = WALL
    if obj.shape == BOX:
        plates = [("body", obj.size, (0, 0, 0))]
    elif obj.shape in (COVER, CONTAINER):
        lid_z = 0.5 * sz - 0.5 * w if obj.shape == COVER else -0.5 * sz + 0.5 * w
        wall_z = -0.5 * w if obj.shape == COVER else 0.5 * w
        plates = [("lid" if obj.shape == COVER else "floor", (sx, sy, w), (0, 0, lid_z)),
                  ("wall_xneg", (w, sy, sz - w), (-0.5 * sx + 0.5 * w, 0, wall_z)),
                  ("wall_xpos", (w, sy, sz - w), (0.5 * sx - 0.5 * w, 0, wall_z)),
                  ("wall_yneg", (sx - 2 * w, w, sz - w), (0, -0.5 * sy + 0.5 * w, wall_z)),
                  ("wall_ypos", (sx - 2 * w, w, sz - w), (0, 0.5 * sy - 0.5 * w, wall_z))]
    else:
        raise ValueError(f"{obj.name}: unknown shape {obj.shape!r}")
    body = "".join(_plate(n, s, c, obj.colour) for n, s, c in plates)
    return (f'<?xml version="1.0"?><sdf version="1.7"><model name="{obj.name}">'
            f'<link name="{obj.name}"><inertial><mass>0.1</mass></inertial>{body}</link>'
            f'</model></sdf>')


def build_block_world(scenario: BlockWorldScenario, meshcat: Meshcat | None = None,
                      keep_observations: bool = False) -> BlockWorld:
    """Build the Diagram of ``scenario``; with ``meshcat`` it is visualised there; with
    ``keep_observations`` an ObservationLog keeps the front-end's every frame."""
    actions = known_actions()
    if scenario.action not in actions:
        raise ValueError(f"unknown action {scenario.action!r}; valid: {', '.join(sorted(actions))}")
    if scenario.perception not in PERCEPTIONS:
        raise ValueError(f"unknown perception {scenario.perception!r}; valid: {', '.join(PERCEPTIONS)}")
    if scenario.timing not in TIMINGS:
        raise ValueError(f"unknown timing {scenario.timing!r}; valid: {', '.join(TIMINGS)}")
    make = actions[scenario.action]
    # "natural" is every action function's default: an action added elsewhere (a test's)
    # that knows no timing regimes is still called as before
    action = (make(scenario.variant) if scenario.timing == "natural"
              else make(scenario.variant, timing=scenario.timing))
    frame_rate = scenario.camera.fps

    builder = DiagramBuilder()
    scene_graph = builder.AddNamedSystem("scene_graph", SceneGraph())
    plant = MultibodyPlant(0.0)  # a geometry container, never simulated
    plant.RegisterAsSourceForSceneGraph(scene_graph)
    parser = Parser(plant)
    parser.package_map().PopulateFromFolder(models_folder())
    ProcessModelDirectives(LoadModelDirectives(resolve_model_url(parser, scenario.directives)),
                           plant, parser)
    for obj in action.objects:
        if obj.kind != "ground":
            parser.AddModelsFromString(block_sdf(obj), "sdf")
    plant.Finalize()

    bodies = {o.name: plant.GetBodyByName(o.name) for o in action.objects if o.kind != "ground"}
    script = builder.AddNamedSystem("scripted_motion",
                                    ScriptedMotion(plant, action.choreography, bodies, action.names))
    to_pose = builder.AddNamedSystem("to_geometry_pose", MultibodyPositionToGeometryPose(plant))
    builder.Connect(script.GetOutputPort("positions"), to_pose.get_input_port())
    builder.Connect(to_pose.get_output_port(), scene_graph.get_source_pose_port(plant.get_source_id()))

    bodies = {o.name: [plant.GetBodyByName(o.name)] for o in action.objects}
    perception, sensor, view = add_perception(
        builder, plant, scene_graph, scenario.camera, scenario.perception, action.names,
        action.kinds, bodies, scenario.noise, scenario.relations)
    builder.Connect(script.GetOutputPort("destroyed"), perception.GetInputPort("destroyed"))
    chain = add_esec_chain(builder, perception.GetOutputPort("observations"), action.names,
                           action.kinds, view, scenario.relations, frame_rate)

    log = None
    if keep_observations:
        observations = perception.GetOutputPort("observations")
        log = builder.AddNamedSystem("observation_log",
                                     ObservationLog(observations.Allocate(), frame_rate))
        builder.Connect(observations, log.get_input_port(0))

    visualizer = None
    if meshcat is not None:
        frame_scene(meshcat, RECORDING_CAMERA, RECORDING_TARGET)
        visualizer = MeshcatVisualizer.AddToBuilder(
            builder, scene_graph, meshcat,
            MeshcatVisualizerParams(role=Role.kIllustration, publish_period=1.0 / frame_rate))
    diagram = builder.Build()
    diagram.set_name(f"block_world_{scenario.action}")
    return BlockWorld(diagram, plant, scene_graph, action, chain, meshcat, visualizer, sensor,
                      view, log)


@dataclass
class SceneRun:
    """The result of simulating a scenario."""

    esec: Esec
    scenario: BlockWorldScenario
    sim_time: float
    wall_time: float
    tracks: Tracks | None = None   # what the chain saw, with keep_tracks


def simulate(world: BlockWorld, record: str | None = None, svg: str | None = None,
             progress=None) -> Esec:
    """Simulate the whole action; optionally save a Meshcat HTML recording and the SVG."""
    if svg:
        write_diagram_svg(world.diagram, svg)
    simulator = Simulator(world.diagram)
    if world.visualizer is not None and record:
        world.visualizer.StartRecording(set_transforms_while_recording=False)
    simulator.Initialize()
    end = world.action.duration
    step = 1.0
    t = 0.0
    while t < end:
        t = min(end, t + step)
        simulator.AdvanceTo(t)
        if progress:
            progress(t, end)
    if world.visualizer is not None and record:
        world.visualizer.StopRecording()
        world.visualizer.PublishRecording()
        write_text(record, world.meshcat.StaticHtml())
    acc = world.chain.accumulator
    return acc.final_esec(acc.GetMyContextFromRoot(simulator.get_context()))


def write_diagram_svg(diagram, path: str) -> str:
    """Draw the Diagram with graphviz; without ``dot`` write the .dot text instead.
    Returns the path written."""
    import shutil

    import pydot
    dot = diagram.GetGraphvizString(max_depth=1)
    if shutil.which("dot") is None:
        path = os.path.splitext(path)[0] + ".dot"
        write_text(path, dot)
        return path
    (graph,) = pydot.graph_from_dot_data(dot)
    with atomic_path(path, suffix=".svg") as tmp:
        graph.write_svg(tmp)
    return path


def simulate_scene(name: str, variant: int = 0, perception: str = "camera",
                   record: str | None = None, svg: str | None = None,
                   progress=None, keep_tracks: bool = False, **overrides) -> SceneRun:
    """Simulate action ``name`` in the block-world scenario (sequences/scenes/
    block_world.yaml), with keyword overrides of its fields (e.g. ``noise=``). With
    ``keep_tracks`` the run's ``tracks`` are the front-end's boxes of every frame the
    chain read (an esec-tracks/1 file of them encodes to the same chain, for the oracle)."""
    scenario = load_scenario(SCENARIO, action=name, variant=variant, perception=perception,
                             **overrides)
    meshcat = local_meshcat() if record else None
    world = build_block_world(scenario, meshcat, keep_observations=keep_tracks)
    start = time.perf_counter()
    esec = simulate(world, record=record, svg=svg, progress=progress)
    wall = time.perf_counter() - start
    tracks = None
    if world.log is not None:
        tracks = observed_tracks(world.log.frames(), world.view, scenario.camera.fps,
                                 before=world.action.duration)
    return SceneRun(esec, scenario, world.action.duration, wall, tracks)
